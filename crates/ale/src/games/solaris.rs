//! Solaris: six BCD digits at $DC/$DD/$DE count tens of points; $D9 holds the lives in its low
//! nibble and reads 0 once the game is over.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Solaris {
    status: Status,
}

impl Default for Solaris {
    fn default() -> Self {
        Solaris { status: Status::with_lives(3) }
    }
}

impl Game for Solaris {
    fn id(&self) -> &'static str {
        "solaris"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xdc, 0xdd, 0xde) * 10;
        self.status.set_score(score);
        let lives_byte = ram.read(0xd9);
        self.status.terminal = lives_byte == 0;
        self.status.lives = lives_byte & 0xf;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
}

super::game_state!(Solaris { status });
