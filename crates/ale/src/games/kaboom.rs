//! Kaboom!: six-digit BCD score at $A5/$A4/$A3; the game ends when the buckets at $A1 are gone
//! or the score reaches its 999,999 maximum. A paddle game; ALE presses FIRE after each reset.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Kaboom {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Kaboom {
    pub fn new() -> Self {
        Kaboom { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Kaboom {
    fn id(&self) -> &'static str {
        "kaboom"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xa5, 0xa4, 0xa3);
        self.reward = score - self.score;
        self.score = score;
        let lives = ram.read(0xa1);
        self.terminal = lives == 0x0 || self.score == 999_999;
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
            1
        }
    }
    fn reset(&mut self) {
        *self = Kaboom::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Right | Action::Left)
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Kaboom { reward, score, terminal });
