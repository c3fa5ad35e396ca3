//! Kung-Fu Master: six-digit BCD score at $9A/$99/$98; the low three bits of $9D are the spare
//! lives, and $9D reads $FF once the game is over.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct KungFuMaster {
    status: Status,
}

impl Default for KungFuMaster {
    fn default() -> Self {
        KungFuMaster { status: Status::with_lives(4) }
    }
}

impl Game for KungFuMaster {
    fn id(&self) -> &'static str {
        "kung_fu_master"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x9a, 0x99, 0x98);
        self.status.set_score(score);
        let lives_byte = ram.read(0x9d);
        self.status.terminal = lives_byte == 0xff;
        self.status.lives = (lives_byte & 0x7) + 1;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::DownRight
                | Action::DownLeft
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
                | Action::UpRightFire
                | Action::UpLeftFire
                | Action::DownRightFire
                | Action::DownLeftFire
        )
    }
}

super::game_state!(KungFuMaster { status });
