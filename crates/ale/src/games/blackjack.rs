//! Blackjack: the player's chips are BCD at $89 (low) and $86 (high); running out of chips
//! writes $0B/$BB there, and 1000 chips or more breaks the bank. Both end the game.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Blackjack {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Blackjack {
    pub fn new() -> Self {
        Blackjack { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Blackjack {
    fn id(&self) -> &'static str {
        "blackjack"
    }
    fn step(&mut self, ram: &mut Ram) {
        let bust = ram.read(0x86) == 0x0b && ram.read(0x89) == 0xbb;
        let score = if bust { 0 } else { ram.bcd2(0x89, 0x86) };
        self.reward = score - self.score;
        self.score = score;
        self.terminal = bust || score >= 1000;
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
            1
        }
    }
    fn reset(&mut self) {
        *self = Blackjack::new();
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
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Blackjack { reward, score, terminal });
