//! Alien: each score digit sits in its own byte ($8B..$83, one sprite index per digit, $80 for
//! a blank); the low nibble of $C0 is the lives left, and the game ends when it reaches 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Alien {
    status: Status,
}

impl Default for Alien {
    fn default() -> Self {
        Alien { status: Status::with_lives(3) }
    }
}

impl Alien {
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
        self.status.set_score(score);
        let lives = ram.read(0xc0) & 15;
        self.status.terminal = lives <= 0;
        self.status.lives = lives;
    }
    fn lives(&self) -> i32 {
        self.status.lives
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
        self.status.lives = ctl.read_ram(0xc0) & 15;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Alien { status });
