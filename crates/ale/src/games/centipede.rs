//! Centipede: six-digit BCD score at $F6/$F5/$F4 (it can be cleared before the game ends, so
//! negative rewards are dropped); lives in bits 4-6 of $ED; bit 6 of $A6 marks game over.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Centipede {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Centipede {
    pub fn new() -> Self {
        Centipede { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Centipede {
    fn id(&self) -> &'static str {
        "centipede"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(118, 117, 116);
        self.reward = score - self.score;
        self.score = score;
        if self.reward < 0 {
            self.reward = 0;
        }
        self.lives = ((ram.read(0xed) >> 4) & 0x7) + 1;
        self.terminal = ram.read(0xa6) & 0x40 != 0;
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
        *self = Centipede::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0x16, 0x56]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xa7, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Centipede { reward, score, terminal, lives });
