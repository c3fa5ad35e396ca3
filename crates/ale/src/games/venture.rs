//! Venture: four BCD score digits at $C7-$C8 in hundreds, spare lives in the low bits of $C6;
//! the end needs no lives left, the sound byte at $CD at $FF and the death flag (bit 7 of $BF).

use super::{Game, Ram, Status};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct Venture {
    status: Status,
}

impl Default for Venture {
    fn default() -> Self {
        Venture { status: Status::with_lives(4) }
    }
}

impl Game for Venture {
    fn id(&self) -> &'static str {
        "venture"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xc8, 0xc7) * 100;
        self.status.set_score(score);
        let lives_byte = ram.read(0xc6);
        let audio_byte = ram.read(0xcd);
        let death_byte = ram.read(0xbf);
        self.status.terminal = lives_byte == 0 && audio_byte == 0xff && death_byte & 0x80 != 0;
        self.status.lives = (lives_byte & 0x7) + 1;
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
}

super::game_state!(Venture { status });
