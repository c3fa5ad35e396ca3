//! Fishing Derby: each player's catch is BCD at $BD (ours) and $BE (the opponent's); the reward
//! is the change in the difference, and the first to reach 99 ends the game. No lives.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct FishingDerby {
    status: Status,
}

impl Default for FishingDerby {
    fn default() -> Self {
        FishingDerby { status: Status::with_lives(0) }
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
        self.status.set_score(score);
        let mine_byte = ram.read(0xbd);
        let theirs_byte = ram.read(0xbe);
        self.status.terminal = mine_byte == 0x99 || theirs_byte == 0x99;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
}

super::game_state!(FishingDerby { status });
