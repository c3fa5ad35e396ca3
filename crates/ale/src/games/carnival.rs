//! Carnival: a four-digit BCD score at $AE/$AD, in tens; the game ends when the bullets at $83
//! run out. ALE reports no lives for it.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Carnival {
    status: Status,
}

impl Default for Carnival {
    fn default() -> Self {
        Carnival { status: Status::with_lives(0) }
    }
}

impl Game for Carnival {
    fn id(&self) -> &'static str {
        "carnival"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xae, 0xad) * 10;
        self.status.set_score(score);
        let ammo = ram.read(0x83);
        self.status.terminal = ammo < 1;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
}

super::game_state!(Carnival { status });
