//! Frostbite: six-digit BCD score at $CA/$C9/$C8; the low nibble of $CC is the spare lives,
//! and the game is over once it is 0 and bit 7 of $F1 is set.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Frostbite {
    status: Status,
}

impl Default for Frostbite {
    fn default() -> Self {
        Frostbite { status: Status::with_lives(4) }
    }
}

impl Game for Frostbite {
    fn id(&self) -> &'static str {
        "frostbite"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xca, 0xc9, 0xc8);
        self.status.set_score(score);
        let lives_byte = ram.read(0xcc) & 0xf;
        let flag = ram.read(0xf1) & 0x80;
        self.status.terminal = lives_byte == 0 && flag != 0;
        self.status.lives = lives_byte + 1;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 1)
    }
}

super::game_state!(Frostbite { status });
