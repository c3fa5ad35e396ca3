//! Keystone Kapers: four-digit BCD score at $9C/$9B; lives at $96. Losing the last life is not
//! yet the end: the game is over only once $88 also reads 0.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct KeystoneKapers {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl KeystoneKapers {
    pub fn new() -> Self {
        KeystoneKapers { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for KeystoneKapers {
    fn id(&self) -> &'static str {
        "keystone_kapers"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x9c, 0x9b);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0x96);
        self.terminal = self.lives == 0 && ram.read(0x88) == 0x00;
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
        *self = KeystoneKapers::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        !matches!(
            a,
            Action::UpRightFire | Action::UpLeftFire | Action::DownRightFire | Action::DownLeftFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Reset]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(KeystoneKapers { reward, score, terminal, lives });
