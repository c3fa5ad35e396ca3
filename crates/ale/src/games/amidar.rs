//! Amidar: six-digit BCD score at $D9/$DA/$DB; the low nibble of $D6 counts the lives, and $D6
//! reads exactly $80 once the last one is gone (the game takes a frame to restart itself).

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Amidar {
    status: Status,
}

impl Default for Amidar {
    fn default() -> Self {
        Amidar { status: Status::with_lives(3) }
    }
}

impl Game for Amidar {
    fn id(&self) -> &'static str {
        "amidar"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xd9, 0xda, 0xdb);
        self.status.set_score(score);
        let lives_byte = ram.read(0xd6);
        self.status.terminal = lives_byte == 0x80;
        self.status.lives = lives_byte & 0xf;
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
        vec![0, 3]
    }
}

super::game_state!(Amidar { status });
