//! Atlantis: BCD score at $A2/$A3/$A1 in hundreds; lives at $F1, which reads $FF at game over.
//! On that last frame $A1 holds garbage, so the frame's reward is dropped and the score kept.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Atlantis {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Atlantis {
    pub fn new() -> Self {
        Atlantis { reward: 0, score: 0, terminal: false, lives: 6 }
    }
}

impl Game for Atlantis {
    fn id(&self) -> &'static str {
        "atlantis"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xa2, 0xa3, 0xa1) * 100;
        self.reward = score - self.score;
        let old_score = self.score;
        self.score = score;
        self.lives = ram.read(0xf1);
        self.terminal = self.lives == 0xff;
        if self.terminal {
            self.reward = 0;
            self.score = old_score;
        }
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
        *self = Atlantis::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::RightFire | Action::LeftFire)
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x8d, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Atlantis { reward, score, terminal, lives });
