//! Tetris: four BCD digits at $71 (low) and $72 (high); bit 7 of $73 marks the game over. The
//! score resets to 0 on a new game, so only gains are rewarded. ALE reports no lives.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Tetris {
    status: Status,
    started: bool,
}

impl Default for Tetris {
    fn default() -> Self {
        Tetris { status: Status::with_lives(0), started: false }
    }
}

impl Game for Tetris {
    fn id(&self) -> &'static str {
        "tetris"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x71, 0x72);
        self.status.reward = if score > self.status.score { score - self.status.score } else { 0 };
        self.status.score = score;
        if !self.started {
            self.started = true;
        }
        let byte = ram.read(0x73);
        self.status.terminal = self.started && byte & 0x80 != 0;
        if self.status.terminal {
            self.status.score = 0;
            self.started = false;
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Right | Action::Left | Action::Down)
    }
}

super::game_state!(Tetris { status, started });
