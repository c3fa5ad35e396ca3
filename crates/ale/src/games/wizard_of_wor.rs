//! Wizard of Wor: BCD score at $86/$88 in hundreds (a leading 8 is a flag, not a digit); lives
//! in the low nibble of $8D, taken only while bit 0 of $D7 is clear (between rounds).

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct WizardOfWor {
    status: Status,
}

impl Default for WizardOfWor {
    fn default() -> Self {
        WizardOfWor { status: Status::with_lives(3) }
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
        self.status.set_score(score);
        let new_lives = ram.read(0x8d) & 15;
        let byte1 = ram.read(0xf4);
        let waiting = ram.read(0xd7) & 0x1 == 0;
        self.status.terminal = new_lives == 0 && byte1 == 0xf8;
        if waiting {
            self.status.lives = new_lives;
        }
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
}

super::game_state!(WizardOfWor { status });
