//! Galaxian: six-digit BCD score at $AE/$AD/$AC, which wraps past 999,990 (a drop is read as a
//! wrap, not a loss); bit 7 of $BF is set at game over; $B9 holds the spare ships shown.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

/// The score counter wraps to 0 at this value.
const MAXIMUM_SCORE: i32 = 1_000_000;

#[derive(Debug, Clone)]
pub struct Galaxian {
    status: Status,
}

impl Default for Galaxian {
    fn default() -> Self {
        Galaxian { status: Status::with_lives(3) }
    }
}

impl Game for Galaxian {
    fn id(&self) -> &'static str {
        "galaxian"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xae, 0xad, 0xac);
        self.status.reward = score - self.status.score;
        if self.status.reward < 0 {
            self.status.reward = (MAXIMUM_SCORE - self.status.score) + score;
        }
        self.status.score = score;
        self.status.terminal = ram.read(0xbf) & 0x80 != 0;
        if self.status.terminal {
            self.status.lives = 0;
        } else {
            self.status.lives = ram.read(0xb9) + 1;
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Left
                | Action::Right
                | Action::Fire
                | Action::LeftFire
                | Action::RightFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        (1..=9).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xb3, mode as i32, 1)
    }
}

super::game_state!(Galaxian { status });
