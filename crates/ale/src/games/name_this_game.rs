//! Name This Game: six-digit BCD score at $C6/$C5/$C4; the low three bits of $C7 are the lives
//! (air and the octopus's reach), and the game ends when they reach 0.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct NameThisGame {
    status: Status,
}

impl Default for NameThisGame {
    fn default() -> Self {
        NameThisGame { status: Status::with_lives(3) }
    }
}

impl Game for NameThisGame {
    fn id(&self) -> &'static str {
        "name_this_game"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xc6, 0xc5, 0xc4);
        self.status.set_score(score);
        self.status.lives = ram.read(0xc7) & 0x7;
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0x08, 0x18, 0x28]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xde, mode as i32, 2)
    }
}

super::game_state!(NameThisGame { status });
