//! Krull: six-digit BCD score at $9E/$9D/$9C, spare lives in the low bits of $9F. No lives
//! left is not enough to end it: $A2 = 3 and $80 = $80 mark the game-over state.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Krull {
    status: Status,
}

impl Default for Krull {
    fn default() -> Self {
        Krull { status: Status::with_lives(3) }
    }
}

impl Game for Krull {
    fn id(&self) -> &'static str {
        "krull"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x9e, 0x9d, 0x9c);
        self.status.set_score(score);
        let lives = ram.read(0x9f);
        let byte1 = ram.read(0xa2);
        let byte2 = ram.read(0x80);
        self.status.terminal = lives == 0 && byte1 == 0x03 && byte2 == 0x80;
        self.status.lives = (lives & 0x7) + 1;
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
}

super::game_state!(Krull { status });
