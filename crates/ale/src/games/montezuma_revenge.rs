//! Montezuma's Revenge: six-digit BCD score at $95/$94/$93, spare lives in the low bits of
//! $BA. The game is over with no spare life left and $FE reading $60 (the death sequence).

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct MontezumaRevenge {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl MontezumaRevenge {
    pub fn new() -> Self {
        MontezumaRevenge { reward: 0, score: 0, terminal: false, lives: 6 }
    }
}

impl Game for MontezumaRevenge {
    fn id(&self) -> &'static str {
        "montezuma_revenge"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x95, 0x94, 0x93);
        self.reward = score - self.score;
        self.score = score;
        let lives = ram.read(0xba);
        let some_byte = ram.read(0xfe);
        self.terminal = lives == 0 && some_byte == 0x60;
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
        *self = MontezumaRevenge::new();
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(MontezumaRevenge { reward, score, terminal, lives });
