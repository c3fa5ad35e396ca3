//! Assault: six BCD score digits at $80-$82 and the lives counter at $E5; the game has no
//! separate game-over flag, so it ends when the counter reaches zero.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Assault {
    status: Status,
}

impl Default for Assault {
    fn default() -> Self {
        Assault { status: Status::with_lives(4) }
    }
}

impl Game for Assault {
    fn id(&self) -> &'static str {
        "assault"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x82, 0x81, 0x80);
        self.status.set_score(score);
        self.status.lives = ram.read(0xe5);
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
}

super::game_state!(Assault { status });
