//! Atlantis: BCD score at $A2/$A3/$A1 in hundreds; lives at $F1, which reads $FF at game over.
//! On that last frame $A1 holds garbage, so the frame's reward is dropped and the score kept.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Atlantis {
    status: Status,
}

impl Default for Atlantis {
    fn default() -> Self {
        Atlantis { status: Status::with_lives(6) }
    }
}

impl Game for Atlantis {
    fn id(&self) -> &'static str {
        "atlantis"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xa2, 0xa3, 0xa1) * 100;
        self.status.reward = score - self.status.score;
        let old_score = self.status.score;
        self.status.score = score;
        self.status.lives = ram.read(0xf1);
        self.status.terminal = self.status.lives == 0xff;
        if self.status.terminal {
            self.status.reward = 0;
            self.status.score = old_score;
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::RightFire | Action::LeftFire)
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x8d, mode as i32, 2)
    }
}

super::game_state!(Atlantis { status });
