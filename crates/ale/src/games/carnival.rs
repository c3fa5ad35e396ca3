//! Carnival: a four-digit BCD score at $AE/$AD, in tens; the game ends when the bullets at $83
//! run out. ALE reports no lives for it.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Carnival {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Carnival {
    pub fn new() -> Self {
        Carnival { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Carnival {
    fn id(&self) -> &'static str {
        "carnival"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xae, 0xad) * 10;
        self.reward = score - self.score;
        self.score = score;
        let ammo = ram.read(0x83);
        self.terminal = ammo < 1;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        0
    }
    fn reset(&mut self) {
        *self = Carnival::new();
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
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Carnival { reward, score, terminal });
