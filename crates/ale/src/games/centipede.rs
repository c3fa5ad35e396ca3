//! Centipede: six-digit BCD score at $F6/$F5/$F4 (it can be cleared before the game ends, so
//! negative rewards are dropped); lives in bits 4-6 of $ED; bit 6 of $A6 marks game over.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Centipede {
    status: Status,
}

impl Default for Centipede {
    fn default() -> Self {
        Centipede { status: Status::with_lives(3) }
    }
}

impl Game for Centipede {
    fn id(&self) -> &'static str {
        "centipede"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(118, 117, 116);
        self.status.set_score(score);
        if self.status.reward < 0 {
            self.status.reward = 0;
        }
        self.status.lives = ((ram.read(0xed) >> 4) & 0x7) + 1;
        self.status.terminal = ram.read(0xa6) & 0x40 != 0;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0x16, 0x56]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xa7, mode as i32, 2)
    }
}

super::game_state!(Centipede { status });
