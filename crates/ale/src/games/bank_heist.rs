//! Bank Heist: six BCD score digits at $D8-$DA, lives at $D5. The lives byte alone reads 0
//! while the last car still drives, so the end also waits for the death timer at $CE.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct BankHeist {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl BankHeist {
    pub fn new() -> Self {
        BankHeist { reward: 0, score: 0, terminal: false, lives: 5 }
    }
}

impl Game for BankHeist {
    fn id(&self) -> &'static str {
        "bank_heist"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xda, 0xd9, 0xd8);
        self.reward = score - self.score;
        self.score = score;
        let death_timer = ram.read(0xce);
        self.lives = ram.read(0xd5);
        self.terminal = death_timer == 0x01 && self.lives == 0x00;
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
        *self = BankHeist::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn modes(&self) -> Vec<u32> {
        (0..8).map(|i| i * 4).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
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

atari2600::persist_fields!(BankHeist { reward, score, terminal, lives });
