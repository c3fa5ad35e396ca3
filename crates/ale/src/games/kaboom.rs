//! Kaboom!: six-digit BCD score at $A5/$A4/$A3; the game ends when the buckets at $A1 are gone
//! or the score reaches its 999,999 maximum. A paddle game; ALE presses FIRE after each reset.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone, Default)]
pub struct Kaboom {
    status: Status,
}

impl Game for Kaboom {
    fn id(&self) -> &'static str {
        "kaboom"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xa5, 0xa4, 0xa3);
        self.status.set_score(score);
        let lives = ram.read(0xa1);
        self.status.terminal = lives == 0x0 || self.status.score == 999_999;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Right | Action::Left)
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
}

super::game_state!(Kaboom { status });
