//! Atlantis II: six-digit BCD score at $A1/$A2/$A3; $F1 counts the installations left and reads
//! $FF once the game is over, when the score is no longer read.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Atlantis2 {
    status: Status,
}

impl Default for Atlantis2 {
    fn default() -> Self {
        Atlantis2 { status: Status::with_lives(0) }
    }
}

impl Game for Atlantis2 {
    fn id(&self) -> &'static str {
        "atlantis2"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.status.lives = ram.read(0xf1);
        self.status.terminal = self.status.lives == 0xff;
        if self.status.terminal {
            self.status.reward = 0;
        } else {
            let score = ram.bcd3(0xa1, 0xa2, 0xa3);
            self.status.set_score(score);
        }
    }
    /// The lives are not touched (ALE leaves them alone here); the next frame sets them.
    fn reset(&mut self) {
        self.status.reward = 0;
        self.status.score = 0;
        self.status.terminal = false;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::RightFire | Action::LeftFire)
    }
}

super::game_state!(Atlantis2 { status });
