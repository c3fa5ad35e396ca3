//! Donkey Kong: BCD score at $88/$87 in hundreds; lives at $A3. With no lives left the game is
//! only over once $8F reads 3 and $8B reads $1F (the last death has played out).

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct DonkeyKong {
    status: Status,
}

impl Default for DonkeyKong {
    fn default() -> Self {
        DonkeyKong { status: Status::with_lives(2) }
    }
}

impl Game for DonkeyKong {
    fn id(&self) -> &'static str {
        "donkey_kong"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x88, 0x87) * 100;
        self.status.set_score(score);
        self.status.lives = ram.read(0xa3);
        self.status.terminal =
            self.status.lives == 0 && ram.read(0x8f) == 0x03 && ram.read(0x8b) == 0x1f;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
}

super::game_state!(DonkeyKong { status });
