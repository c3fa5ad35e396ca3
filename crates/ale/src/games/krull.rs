//! Krull: six-digit BCD score at $9E/$9D/$9C, spare lives in the low bits of $9F. No lives
//! left is not enough to end it: $A2 = 3 and $80 = $80 mark the game-over state.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Krull {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Krull {
    pub fn new() -> Self {
        Krull { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Krull {
    fn id(&self) -> &'static str {
        "krull"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x9e, 0x9d, 0x9c);
        self.reward = score - self.score;
        self.score = score;
        let lives = ram.read(0x9f);
        let byte1 = ram.read(0xa2);
        let byte2 = ram.read(0x80);
        self.terminal = lives == 0 && byte1 == 0x03 && byte2 == 0x80;
        self.lives = (lives & 0x7) + 1;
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
        *self = Krull::new();
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Krull { reward, score, terminal, lives });
