//! Pitfall II: six-digit BCD score at $C9/$C8/$C7, starting at 4,000. There are no lives, and
//! ALE takes the top score of 199,000 as the only end. ALE pushes UP after each reset.

use super::{Game, Ram};
use crate::action::{Action, Input};

/// The score a game starts with.
const START_SCORE: i32 = 4000;
/// The score the game never goes past.
const MAXIMUM_SCORE: i32 = 199_000;

#[derive(Debug, Clone)]
pub struct Pitfall2 {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Pitfall2 {
    pub fn new() -> Self {
        Pitfall2 { reward: 0, score: START_SCORE, terminal: false, lives: 1 }
    }
}

impl Game for Pitfall2 {
    fn id(&self) -> &'static str {
        "pitfall2"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xc9, 0xc8, 0xc7);
        self.reward = score - self.score;
        self.score = score;
        self.lives = 1;
        self.terminal = self.score == MAXIMUM_SCORE;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        if self.terminal {
            0
        } else {
            self.lives
        }
    }
    fn reset(&mut self) {
        *self = Pitfall2::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Up)]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Pitfall2 { reward, score, terminal, lives });
