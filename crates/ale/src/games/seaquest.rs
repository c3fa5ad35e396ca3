//! Seaquest: six-digit BCD score at $BA/$B9/$B8, game over when $A3 is non-zero, lives are
//! $BB + 1. Every one of the 18 actions is in the minimal set.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Seaquest {
    status: Status,
}

impl Default for Seaquest {
    fn default() -> Self {
        Seaquest { status: Status::with_lives(4) }
    }
}

impl Game for Seaquest {
    fn id(&self) -> &'static str {
        "seaquest"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xba, 0xb9, 0xb8);
        self.status.set_score(score);
        self.status.terminal = ram.read(0xa3) != 0;
        self.status.lives = ram.read(0xbb) + 1;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
}

super::game_state!(Seaquest { status });
