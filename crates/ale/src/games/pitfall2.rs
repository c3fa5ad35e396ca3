//! Pitfall II: six-digit BCD score at $C9/$C8/$C7, starting at 4,000. There are no lives, and
//! ALE takes the top score of 199,000 as the only end. ALE pushes UP after each reset.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

/// The score a game starts with.
const START_SCORE: i32 = 4000;
/// The score the game never goes past.
const MAXIMUM_SCORE: i32 = 199_000;

#[derive(Debug, Clone)]
pub struct Pitfall2 {
    status: Status,
}

impl Default for Pitfall2 {
    fn default() -> Self {
        Pitfall2 { status: Status::with_lives(1).scoring_from(START_SCORE) }
    }
}

impl Game for Pitfall2 {
    fn id(&self) -> &'static str {
        "pitfall2"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xc9, 0xc8, 0xc7);
        self.status.set_score(score);
        self.status.lives = 1;
        self.status.terminal = self.status.score == MAXIMUM_SCORE;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Up)]
    }
}

super::game_state!(Pitfall2 { status });
