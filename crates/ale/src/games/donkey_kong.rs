//! Donkey Kong: BCD score at $88/$87 in hundreds; lives at $A3. With no lives left the game is
//! only over once $8F reads 3 and $8B reads $1F (the last death has played out).

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct DonkeyKong {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl DonkeyKong {
    pub fn new() -> Self {
        DonkeyKong { reward: 0, score: 0, terminal: false, lives: 2 }
    }
}

impl Game for DonkeyKong {
    fn id(&self) -> &'static str {
        "donkey_kong"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x88, 0x87) * 100;
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xa3);
        self.terminal = self.lives == 0 && ram.read(0x8f) == 0x03 && ram.read(0x8b) == 0x1f;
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
        *self = DonkeyKong::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(DonkeyKong { reward, score, terminal, lives });
