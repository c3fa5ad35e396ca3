//! Time Pilot: a four-digit BCD score at $8D/$8F in hundreds, game over when $A0 is non-zero.
//! Spare lives ($8B) are only read while flying ($80 low nibble = 2); elsewhere it is garbage.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct TimePilot {
    status: Status,
}

impl Default for TimePilot {
    fn default() -> Self {
        TimePilot { status: Status::with_lives(5) }
    }
}

impl Game for TimePilot {
    fn id(&self) -> &'static str {
        "time_pilot"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x8d, 0x8f) * 100;
        self.status.set_score(score);
        let lives_byte = ram.read(0x8b) & 0x7;
        let screen_byte = ram.read(0x80) & 0xf;
        self.status.terminal = ram.read(0xa0) != 0;
        if screen_byte == 2 {
            self.status.lives = lives_byte + 1;
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2]
    }
}

super::game_state!(TimePilot { status });
