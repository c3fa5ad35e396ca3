//! Atlantis II: six-digit BCD score at $A1/$A2/$A3; $F1 counts the installations left and reads
//! $FF once the game is over, when the score is no longer read.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Atlantis2 {
    reward: i32,
    score: i32,
    terminal: bool,
    /// Not touched by `reset` (ALE leaves it alone there); the next frame sets it.
    lives: i32,
}

impl Atlantis2 {
    pub fn new() -> Self {
        Atlantis2 { reward: 0, score: 0, terminal: false, lives: 0 }
    }
}

impl Game for Atlantis2 {
    fn id(&self) -> &'static str {
        "atlantis2"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.lives = ram.read(0xf1);
        self.terminal = self.lives == 0xff;
        if self.terminal {
            self.reward = 0;
        } else {
            let score = ram.bcd3(0xa1, 0xa2, 0xa3);
            self.reward = score - self.score;
            self.score = score;
        }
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
        self.reward = 0;
        self.score = 0;
        self.terminal = false;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::RightFire | Action::LeftFire)
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Atlantis2 { reward, score, terminal, lives });
