//! Solaris: six BCD digits at $DC/$DD/$DE count tens of points; $D9 holds the lives in its low
//! nibble and reads 0 once the game is over.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Solaris {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Solaris {
    pub fn new() -> Self {
        Solaris { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Solaris {
    fn id(&self) -> &'static str {
        "solaris"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xdc, 0xdd, 0xde) * 10;
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xd9);
        self.terminal = lives_byte == 0;
        self.lives = lives_byte & 0xf;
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
        *self = Solaris::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Solaris { reward, score, terminal, lives });
