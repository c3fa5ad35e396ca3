//! Flag Capture: BCD flag count at $EA; the game ends when the 75-second BCD timer at $EB runs
//! out. Only the one-player variations (8-10) are offered.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct FlagCapture {
    status: Status,
}

impl Game for FlagCapture {
    fn id(&self) -> &'static str {
        "flag_capture"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0xea);
        self.status.set_score(score);
        self.status.terminal = ram.bcd1(0xeb) == 0;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![8, 9, 10]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xd6, mode as i32, 2)
    }
}

super::game_state!(FlagCapture { status });
