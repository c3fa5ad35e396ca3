//! James Bond 007: six-digit BCD score at $DC/$DD/$DE, lives in the low nibble of $86 (plus
//! one); the game is over when none are left and $8C shows the end screen ($68).

use super::{Game, ModeControl, ModeUnreachable, Ram, MAX_MODE_PRESSES};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct JamesBond {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl JamesBond {
    pub fn new() -> Self {
        JamesBond { reward: 0, score: 0, terminal: false, lives: 6 }
    }
}

impl Game for JamesBond {
    fn id(&self) -> &'static str {
        "jamesbond"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xdc, 0xdd, 0xde);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0x86) & 0xf;
        let screen = ram.read(0x8c);
        self.terminal = lives_byte == 0 && screen == 0x68;
        self.lives = lives_byte + 1;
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
        *self = JamesBond::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // $8C holds the mode, or the mode + $48 on the title screen.
        let m = mode as i32;
        let reached = |ctl: &mut dyn ModeControl| {
            let v = ctl.read_ram(0x8c);
            v == m || v == m + 0x48
        };
        let mut presses = 0;
        while !reached(ctl) {
            if presses == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            ctl.press_select(20, self);
            presses += 1;
        }
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(JamesBond { reward, score, terminal, lives });
