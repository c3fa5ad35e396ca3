//! Pitfall!: six-digit BCD score at $D7/$D6/$D5, starting at 2000; the high nibble of $80 is
//! the lives as a bit pattern ($A, $8, $0), and the game is over at $0 once $9E is non-zero.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Pitfall {
    status: Status,
}

impl Default for Pitfall {
    fn default() -> Self {
        Pitfall { status: Status::with_lives(3).scoring_from(2000) }
    }
}

impl Game for Pitfall {
    fn id(&self) -> &'static str {
        "pitfall"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xd7, 0xd6, 0xd5);
        self.status.set_score(score);
        let lives_byte = ram.read(0x80) >> 4;
        let logo_timer = ram.read(0x9e);
        self.status.terminal = lives_byte == 0 && logo_timer != 0;
        self.status.lives = match lives_byte {
            0xa => 3,
            0x8 => 2,
            _ => 1,
        };
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Up)]
    }
}

super::game_state!(Pitfall { status });
