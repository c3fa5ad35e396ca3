//! Bowling: BCD score at $A1 (low) and $A6 (high); the frame counter at $A4 passes $10 after
//! the tenth frame. No lives.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Bowling {
    status: Status,
}

impl Default for Bowling {
    fn default() -> Self {
        Bowling { status: Status::with_lives(0) }
    }
}

impl Game for Bowling {
    fn id(&self) -> &'static str {
        "bowling"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xa1, 0xa6);
        self.status.set_score(score);
        let round = ram.read(0xa4);
        self.status.terminal = round > 0x10;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Down
                | Action::UpFire
                | Action::DownFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2, 4]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x02, mode as i32, 2)
    }
}

super::game_state!(Bowling { status });
