//! Tetris: four BCD digits at $71 (low) and $72 (high); bit 7 of $73 marks the game over. The
//! score resets to 0 on a new game, so only gains are rewarded. ALE reports no lives.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Tetris {
    reward: i32,
    score: i32,
    terminal: bool,
    started: bool,
    lives: i32,
}

impl Tetris {
    pub fn new() -> Self {
        Tetris { reward: 0, score: 0, terminal: false, started: false, lives: 0 }
    }
}

impl Game for Tetris {
    fn id(&self) -> &'static str {
        "tetris"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x71, 0x72);
        self.reward = if score > self.score { score - self.score } else { 0 };
        self.score = score;
        if !self.started {
            self.started = true;
        }
        let byte = ram.read(0x73);
        self.terminal = self.started && byte & 0x80 != 0;
        if self.terminal {
            self.score = 0;
            self.started = false;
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
        *self = Tetris::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Right | Action::Left | Action::Down)
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Tetris { reward, score, terminal, started, lives });
