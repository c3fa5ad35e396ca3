//! Seaquest: six-digit BCD score at $BA/$B9/$B8, game over when $A3 is non-zero, lives are
//! $BB + 1. Every one of the 18 actions is in the minimal set.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Seaquest {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Seaquest {
    pub fn new() -> Self {
        Seaquest { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for Seaquest {
    fn id(&self) -> &'static str {
        "seaquest"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xba, 0xb9, 0xb8);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.read(0xa3) != 0;
        self.lives = ram.read(0xbb) + 1;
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
        *self = Seaquest::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Seaquest { reward, score, terminal, lives });
