//! Battle Zone: the score, in thousands, is three digits spread over $9D/$9E where a nibble
//! of $A stands for a blank (0); the low nibble of $BA holds the lives, none left ends it.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct BattleZone {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl BattleZone {
    pub fn new() -> Self {
        BattleZone { reward: 0, score: 0, terminal: false, lives: 5 }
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
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xba) & 0xf;
        self.terminal = self.lives == 0;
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
        *self = BattleZone::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xa1, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(BattleZone { reward, score, terminal, lives });
