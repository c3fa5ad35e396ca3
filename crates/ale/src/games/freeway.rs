//! Freeway: the crossings are two BCD digits at $E7 (RAM 103); a reward is one per crossing,
//! clamped so the score's reset reads as nothing. The timer's end sets RAM 22 to 1.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Freeway {
    status: Status,
}

impl Default for Freeway {
    fn default() -> Self {
        Freeway { status: Status::with_lives(0) }
    }
}

impl Game for Freeway {
    fn id(&self) -> &'static str {
        "freeway"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(103);
        self.status.reward = (score - self.status.score).clamp(0, 1);
        self.status.score = score;
        self.status.terminal = ram.read(22) == 1;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Up | Action::Down)
    }
    fn modes(&self) -> Vec<u32> {
        (0..8).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 1)
    }
}

super::game_state!(Freeway { status });
