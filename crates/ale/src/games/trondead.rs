//! TRON Deadly Discs: six-digit BCD score at $BF/$BE/$BD; $C8 counts the hits taken, and the
//! fifth ends the game (lives are what is left of five).

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Trondead {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Trondead {
    pub fn new() -> Self {
        Trondead { reward: 0, score: 0, terminal: false, lives: 5 }
    }
}

impl Game for Trondead {
    fn id(&self) -> &'static str {
        "trondead"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xbf, 0xbe, 0xbd);
        self.reward = score - self.score;
        self.score = score;
        let hit_count = ram.read(0xc8);
        self.terminal = hit_count == 5;
        self.lives = 5 - hit_count;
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
        *self = Trondead::new();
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

atari2600::persist_fields!(Trondead { reward, score, terminal, lives });
