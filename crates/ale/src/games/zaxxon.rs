//! Zaxxon: a four-digit BCD score at $E9/$E8 in hundreds, lives in the low bits of $EA. The
//! lives byte is 0 until the game is reset, so ALE's reset sequence is what starts the game.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Zaxxon {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Zaxxon {
    pub fn new() -> Self {
        Zaxxon { reward: 0, score: 0, terminal: false, lives: 5 }
    }
}

impl Game for Zaxxon {
    fn id(&self) -> &'static str {
        "zaxxon"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xe9, 0xe8) * 100;
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xea) & 0x7;
        self.terminal = lives_byte == 0;
        self.lives = lives_byte;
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
        *self = Zaxxon::new();
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 8, 16, 24]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x82, mode as i32, 10)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Zaxxon { reward, score, terminal, lives });
