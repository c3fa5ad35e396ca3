//! Zaxxon: a four-digit BCD score at $E9/$E8 in hundreds, lives in the low bits of $EA. The
//! lives byte is 0 until the game is reset, so ALE's reset sequence is what starts the game.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Zaxxon {
    status: Status,
}

impl Default for Zaxxon {
    fn default() -> Self {
        Zaxxon { status: Status::with_lives(5) }
    }
}

impl Game for Zaxxon {
    fn id(&self) -> &'static str {
        "zaxxon"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xe9, 0xe8) * 100;
        self.status.set_score(score);
        let lives_byte = ram.read(0xea) & 0x7;
        self.status.terminal = lives_byte == 0;
        self.status.lives = lives_byte;
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 8, 16, 24]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x82, mode as i32, 10)
    }
}

super::game_state!(Zaxxon { status });
