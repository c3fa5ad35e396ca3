//! Wizard of Wor: BCD score at $86/$88 in hundreds (a leading 8 is a flag, not a digit); lives
//! in the low nibble of $8D, taken only while bit 0 of $D7 is clear (between rounds).

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct WizardOfWor {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl WizardOfWor {
    pub fn new() -> Self {
        WizardOfWor { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for WizardOfWor {
    fn id(&self) -> &'static str {
        "wizard_of_wor"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.bcd2(0x86, 0x88);
        if score >= 8000 {
            score -= 8000;
        }
        score *= 100;
        self.reward = score - self.score;
        self.score = score;
        let new_lives = ram.read(0x8d) & 15;
        let byte1 = ram.read(0xf4);
        let waiting = ram.read(0xd7) & 0x1 == 0;
        self.terminal = new_lives == 0 && byte1 == 0xf8;
        if waiting {
            self.lives = new_lives;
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
        *self = WizardOfWor::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(WizardOfWor { reward, score, terminal, lives });
