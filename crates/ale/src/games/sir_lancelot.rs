//! Sir Lancelot: six-digit BCD score at $A0/$9F/$9E; lives at $A9. The game is over when no
//! lives are left and $A7 reads $A0.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct SirLancelot {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl SirLancelot {
    pub fn new() -> Self {
        SirLancelot { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for SirLancelot {
    fn id(&self) -> &'static str {
        "sir_lancelot"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xa0, 0x9f, 0x9e);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xa9);
        self.terminal = self.lives == 0 && ram.read(0xa7) == 0xa0;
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
            self.lives
        }
    }
    fn reset(&mut self) {
        *self = SirLancelot::new();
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
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Reset, Input::Play(Action::Left)]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(SirLancelot { reward, score, terminal, lives });
