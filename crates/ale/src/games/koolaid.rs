//! Kool-Aid Man: the score is four BCD digits at $80-$81 in hundreds of points; the game
//! ends when $D1 reads $80. No lives.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Koolaid {
    status: Status,
}

impl Default for Koolaid {
    fn default() -> Self {
        Koolaid { status: Status::with_lives(0) }
    }
}

impl Game for Koolaid {
    fn id(&self) -> &'static str {
        "koolaid"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x81, 0x80) * 100;
        self.status.set_score(score);
        self.status.terminal = ram.read(0xd1) == 0x80;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpRight
                | Action::UpLeft
                | Action::DownRight
                | Action::DownLeft
        )
    }
}

super::game_state!(Koolaid { status });
