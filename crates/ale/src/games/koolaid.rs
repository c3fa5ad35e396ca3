//! Kool-Aid Man: the score is four BCD digits at $80-$81 in hundreds of points; the game
//! ends when $D1 reads $80. No lives.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Koolaid {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Koolaid {
    pub fn new() -> Self {
        Koolaid { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Koolaid {
    fn id(&self) -> &'static str {
        "koolaid"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x81, 0x80) * 100;
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.read(0xd1) == 0x80;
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
        *self = Koolaid::new();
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
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Koolaid { reward, score, terminal });
