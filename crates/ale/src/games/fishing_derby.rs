//! Fishing Derby: each player's catch is BCD at $BD (ours) and $BE (the opponent's); the reward
//! is the change in the difference, and the first to reach 99 ends the game. No lives.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct FishingDerby {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl FishingDerby {
    pub fn new() -> Self {
        FishingDerby { reward: 0, score: 0, terminal: false }
    }
}

impl Game for FishingDerby {
    fn id(&self) -> &'static str {
        "fishing_derby"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mine = ram.bcd1(0xbd).max(0);
        let theirs = ram.bcd1(0xbe).max(0);
        let score = mine - theirs;
        self.reward = score - self.score;
        self.score = score;
        let mine_byte = ram.read(0xbd);
        let theirs_byte = ram.read(0xbe);
        self.terminal = mine_byte == 0x99 || theirs_byte == 0x99;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        0
    }
    fn reset(&mut self) {
        *self = FishingDerby::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(FishingDerby { reward, score, terminal });
