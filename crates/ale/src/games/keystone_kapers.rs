//! Keystone Kapers: four-digit BCD score at $9C/$9B; lives at $96. Losing the last life is not
//! yet the end: the game is over only once $88 also reads 0.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct KeystoneKapers {
    status: Status,
}

impl Default for KeystoneKapers {
    fn default() -> Self {
        KeystoneKapers { status: Status::with_lives(3) }
    }
}

impl Game for KeystoneKapers {
    fn id(&self) -> &'static str {
        "keystone_kapers"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x9c, 0x9b);
        self.status.set_score(score);
        self.status.lives = ram.read(0x96);
        self.status.terminal = self.status.lives == 0 && ram.read(0x88) == 0x00;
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
}

super::game_state!(KeystoneKapers { status });
