//! Flag Capture: BCD flag count at $EA; the game ends when the 75-second BCD timer at $EB runs
//! out. Only the one-player variations (8-10) are offered.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct FlagCapture {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl FlagCapture {
    pub fn new() -> Self {
        FlagCapture { reward: 0, score: 0, terminal: false }
    }
}

impl Game for FlagCapture {
    fn id(&self) -> &'static str {
        "flag_capture"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0xea);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.bcd1(0xeb) == 0;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        if self.terminal {
            0
        } else {
            1
        }
    }
    fn reset(&mut self) {
        *self = FlagCapture::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![8, 9, 10]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xd6, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(FlagCapture { reward, score, terminal });
