//! Basic Math: the score (correct answers) is one BCD byte at $84; $86 turns non-zero on the
//! final score screen, which ends the game without missing the last answer's point.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct BasicMath {
    status: Status,
}

impl Game for BasicMath {
    fn id(&self) -> &'static str {
        "basic_math"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0x84);
        self.status.set_score(score);
        self.status.terminal = ram.bcd1(0x86) != 0;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop | Action::Fire | Action::Up | Action::Right | Action::Left | Action::Down
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![5, 6, 7, 8]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xc5, mode as i32, 2)
    }
}

super::game_state!(BasicMath { status });
