//! H.E.R.O.: six-digit BCD score at $B9/$B8/$B7; $B3 counts the lives and the game ends when
//! it reaches 0.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Hero {
    status: Status,
}

impl Default for Hero {
    fn default() -> Self {
        Hero { status: Status::with_lives(4) }
    }
}

impl Game for Hero {
    fn id(&self) -> &'static str {
        "hero"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xb9, 0xb8, 0xb7);
        self.status.set_score(score);
        self.status.lives = ram.read(0xb3);
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        (0..5).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 1)
    }
}

super::game_state!(Hero { status });
