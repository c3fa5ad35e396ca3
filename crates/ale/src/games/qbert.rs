//! Q*bert: lives byte at $88 (2 at the start, $FE once dead), six-digit BCD score at
//! $DB/$DA/$D9. The reward is withheld on the terminal frame, when the game may reset itself.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct QBert {
    reward: i32,
    score: i32,
    terminal: bool,
    last_lives: i32,
    lives: i32,
}

impl QBert {
    pub fn new() -> Self {
        QBert { reward: 0, score: 0, terminal: false, last_lives: 2, lives: 4 }
    }
}

impl Game for QBert {
    fn id(&self) -> &'static str {
        "qbert"
    }
    fn step(&mut self, ram: &mut Ram) {
        let lives_value = ram.read(0x88);
        // Dead ($FE), or died and restarted within one frame (2 right after -1).
        self.terminal = lives_value == 0xfe || (lives_value == 0x02 && self.last_lives == -1);
        let signed = lives_value as u8 as i8 as i32;
        if self.last_lives - 1 == signed {
            self.lives -= 1;
        }
        self.last_lives = signed;
        if !self.terminal {
            let score = ram.bcd3(0xdb, 0xda, 0xd9);
            self.reward = score - self.score;
            self.score = score;
        } else {
            self.reward = 0;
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
        *self = QBert::new();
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
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(QBert { reward, score, terminal, last_lives, lives });
