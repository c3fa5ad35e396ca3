//! Sir Lancelot: six-digit BCD score at $A0/$9F/$9E; lives at $A9. The game is over when no
//! lives are left and $A7 reads $A0.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct SirLancelot {
    status: Status,
}

impl Default for SirLancelot {
    fn default() -> Self {
        SirLancelot { status: Status::with_lives(3) }
    }
}

impl Game for SirLancelot {
    fn id(&self) -> &'static str {
        "sir_lancelot"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xa0, 0x9f, 0x9e);
        self.status.set_score(score);
        self.status.lives = ram.read(0xa9);
        self.status.terminal = self.status.lives == 0 && ram.read(0xa7) == 0xa0;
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
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Reset, Input::Play(Action::Left)]
    }
}

super::game_state!(SirLancelot { status });
