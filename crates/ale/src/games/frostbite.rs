//! Frostbite: six-digit BCD score at $CA/$C9/$C8; the low nibble of $CC is the spare lives,
//! and the game is over once it is 0 and bit 7 of $F1 is set.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Frostbite {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Frostbite {
    pub fn new() -> Self {
        Frostbite { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for Frostbite {
    fn id(&self) -> &'static str {
        "frostbite"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xca, 0xc9, 0xc8);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xcc) & 0xf;
        let flag = ram.read(0xf1) & 0x80;
        self.terminal = lives_byte == 0 && flag != 0;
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
        *self = Frostbite::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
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

atari2600::persist_fields!(Frostbite { reward, score, terminal, lives });
