//! Montezuma's Revenge: six-digit BCD score at $95/$94/$93, spare lives in the low bits of
//! $BA. The game is over with no spare life left and $FE reading $60 (the death sequence).

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct MontezumaRevenge {
    status: Status,
}

impl Default for MontezumaRevenge {
    fn default() -> Self {
        MontezumaRevenge { status: Status::with_lives(6) }
    }
}

impl Game for MontezumaRevenge {
    fn id(&self) -> &'static str {
        "montezuma_revenge"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x95, 0x94, 0x93);
        self.status.set_score(score);
        let lives = ram.read(0xba);
        let some_byte = ram.read(0xfe);
        self.status.terminal = lives == 0 && some_byte == 0x60;
        self.status.lives = (lives & 0x7) + 1;
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
}

super::game_state!(MontezumaRevenge { status });
