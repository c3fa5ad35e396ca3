//! Battle Zone: the score, in thousands, is three digits spread over $9D/$9E where a nibble
//! of $A stands for a blank (0); the low nibble of $BA holds the lives, none left ends it.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct BattleZone {
    status: Status,
}

impl Default for BattleZone {
    fn default() -> Self {
        BattleZone { status: Status::with_lives(5) }
    }
}

/// A digit nibble, with the blank ($A) read as 0.
fn digit(v: i32) -> i32 {
    if v == 10 {
        0
    } else {
        v
    }
}

impl Game for BattleZone {
    fn id(&self) -> &'static str {
        "battle_zone"
    }
    fn step(&mut self, ram: &mut Ram) {
        let first = ram.read(0x9d);
        let first_left = digit((first - (first & 15)) >> 4);
        let second = ram.read(0x9e);
        let second_right = digit(second & 15);
        let second_left = digit((second - (second & 15)) >> 4);
        let score = (first_left + 10 * second_right + 100 * second_left) * 1000;
        self.status.set_score(score);
        self.status.lives = ram.read(0xba) & 0xf;
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xa1, mode as i32, 2)
    }
}

super::game_state!(BattleZone { status });
