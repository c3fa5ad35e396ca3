//! River Raid: each score digit is a sprite offset (digit * 8) at RAM 77..87, odd bytes; the
//! lives byte at $C0 reads $58 before the first life and $59 on the last, so both end it.

use super::{Game, Ram, Status};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct RiverRaid {
    status: Status,
    lives_byte: i32,
}

impl Default for RiverRaid {
    fn default() -> Self {
        RiverRaid { status: Status::default(), lives_byte: 0x58 }
    }
}

impl RiverRaid {
    fn numeric_lives(&self) -> i32 {
        match self.lives_byte {
            0x58 => 4,
            0x59 => 1,
            b => b / 8 + 1,
        }
    }
}

/// A score digit from its sprite offset; anything else reads as 0, as ALE's table does.
fn digit(v: i32) -> i32 {
    if v % 8 == 0 && v <= 72 {
        v / 8
    } else {
        0
    }
}

impl Game for RiverRaid {
    fn id(&self) -> &'static str {
        "riverraid"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = 0;
        for (addr, weight) in [(87, 1), (85, 10), (83, 100), (81, 1000), (79, 10000), (77, 100000)]
        {
            score += weight * digit(ram.read(addr));
        }
        self.status.set_score(score);
        let byte = ram.read(0xc0);
        self.status.terminal = byte == 0x58 && self.lives_byte == 0x59;
        self.lives_byte = byte;
    }
    fn lives(&self) -> i32 {
        if self.status.terminal {
            0
        } else {
            self.numeric_lives()
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
}

super::game_state!(RiverRaid { status, lives_byte });
