//! Name This Game: six-digit BCD score at $C6/$C5/$C4; the low three bits of $C7 are the lives
//! (air and the octopus's reach), and the game ends when they reach 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct NameThisGame {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl NameThisGame {
    pub fn new() -> Self {
        NameThisGame { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for NameThisGame {
    fn id(&self) -> &'static str {
        "name_this_game"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xc6, 0xc5, 0xc4);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xc7) & 0x7;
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
        *self = NameThisGame::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0x08, 0x18, 0x28]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xde, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(NameThisGame { reward, score, terminal, lives });
