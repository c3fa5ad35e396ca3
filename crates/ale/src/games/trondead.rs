//! TRON Deadly Discs: six-digit BCD score at $BF/$BE/$BD; $C8 counts the hits taken, and the
//! fifth ends the game (lives are what is left of five).

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Trondead {
    status: Status,
}

impl Default for Trondead {
    fn default() -> Self {
        Trondead { status: Status::with_lives(5) }
    }
}

impl Game for Trondead {
    fn id(&self) -> &'static str {
        "trondead"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xbf, 0xbe, 0xbd);
        self.status.set_score(score);
        let hit_count = ram.read(0xc8);
        self.status.terminal = hit_count == 5;
        self.status.lives = 5 - hit_count;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
}

super::game_state!(Trondead { status });
