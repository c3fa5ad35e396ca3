//! Alien: each score digit sits in its own byte ($8B..$83, one sprite index per digit, $80 for
//! a blank); the low nibble of $C0 is the lives left, and the game ends when it reaches 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Alien {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Alien {
    pub fn new() -> Self {
        Alien { reward: 0, score: 0, terminal: false, lives: 3 }
    }

    /// A digit byte holds the digit's sprite offset (digit * 8); $80 draws a blank.
    fn digit(ram: &mut Ram, offset: u8) -> i32 {
        let byte = ram.read(offset);
        if byte == 0x80 {
            0
        } else {
            byte >> 3
        }
    }
}

impl Game for Alien {
    fn id(&self) -> &'static str {
        "alien"
    }
    fn step(&mut self, ram: &mut Ram) {
        let b1 = Self::digit(ram, 0x8b);
        let b2 = Self::digit(ram, 0x89);
        let b3 = Self::digit(ram, 0x87);
        let b4 = Self::digit(ram, 0x85);
        let b5 = Self::digit(ram, 0x83);
        let score = (b1 + b2 * 10 + b3 * 100 + b4 * 1000 + b5 * 10000) * 10;
        self.reward = score - self.score;
        self.score = score;
        let lives = ram.read(0xc0) & 15;
        self.terminal = lives <= 0;
        self.lives = lives;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        self.lives
    }
    fn reset(&mut self) {
        *self = Alien::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x81, mode as i32, 1)?;
        self.lives = ctl.read_ram(0xc0) & 15;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Alien { reward, score, terminal, lives });
