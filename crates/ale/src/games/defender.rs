//! Defender: six score digits, one per byte in the low nibbles of $9C-$A1 (ones first, $A for
//! a blank); $C2 counts the lives and the game ends when it reaches 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Defender {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Defender {
    pub fn new() -> Self {
        Defender { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Defender {
    fn id(&self) -> &'static str {
        "defender"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut mult = 1;
        let mut score = 0;
        for digit in 0..6 {
            let mut v = ram.read(0x9c + digit) & 0xf;
            if v == 0xa {
                v = 0;
            }
            score += v * mult;
            mult *= 10;
        }
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xc2);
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
        *self = Defender::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        // Games 1-9, then the easy game the cartridge numbers 16.
        let mut modes: Vec<u32> = (1..10).collect();
        modes.push(16);
        modes
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x9b, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Defender { reward, score, terminal, lives });
