//! Blackjack: the player's chips are BCD at $89 (low) and $86 (high); running out of chips
//! writes $0B/$BB there, and 1000 chips or more breaks the bank. Both end the game.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct Blackjack {
    status: Status,
}

impl Game for Blackjack {
    fn id(&self) -> &'static str {
        "blackjack"
    }
    fn step(&mut self, ram: &mut Ram) {
        let bust = ram.read(0x86) == 0x0b && ram.read(0x89) == 0xbb;
        let score = if bust { 0 } else { ram.bcd2(0x89, 0x86) };
        self.status.set_score(score);
        self.status.terminal = bust || score >= 1000;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Up | Action::Down)
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
    /// ALE widens the paddle range for this game, so that every bet and betting action can be reached.
    fn paddle_max(&self) -> Option<i32> {
        Some(795_000)
    }
}

super::game_state!(Blackjack { status });
