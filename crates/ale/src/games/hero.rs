//! H.E.R.O.: six-digit BCD score at $B9/$B8/$B7; $B3 counts the lives and the game ends when
//! it reaches 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Hero {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Hero {
    pub fn new() -> Self {
        Hero { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for Hero {
    fn id(&self) -> &'static str {
        "hero"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xb9, 0xb8, 0xb7);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xb3);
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
        *self = Hero::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        (0..5).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x80, mode as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Hero { reward, score, terminal, lives });
