//! Q*bert: lives byte at $88 (2 at the start, $FE once dead), six-digit BCD score at
//! $DB/$DA/$D9. The reward is withheld on the terminal frame, when the game may reset itself.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct QBert {
    status: Status,
    last_lives: i32,
}

impl Default for QBert {
    fn default() -> Self {
        QBert { status: Status::with_lives(4), last_lives: 2 }
    }
}

impl Game for QBert {
    fn id(&self) -> &'static str {
        "qbert"
    }
    fn step(&mut self, ram: &mut Ram) {
        let lives_value = ram.read(0x88);
        // Dead ($FE), or died and restarted within one frame (2 right after -1).
        self.status.terminal =
            lives_value == 0xfe || (lives_value == 0x02 && self.last_lives == -1);
        let signed = lives_value as u8 as i8 as i32;
        if self.last_lives - 1 == signed {
            self.status.lives -= 1;
        }
        self.last_lives = signed;
        if !self.status.terminal {
            let score = ram.bcd3(0xdb, 0xda, 0xd9);
            self.status.set_score(score);
        } else {
            self.status.reward = 0;
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop | Action::Fire | Action::Up | Action::Right | Action::Left | Action::Down
        )
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
}

super::game_state!(QBert { status, last_lives });
