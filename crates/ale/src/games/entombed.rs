//! Entombed: the score is the binary row count at $E3; the low two bits of $C7 hold the lives
//! and the game ends at 0. ALE reports one life, and presses FIRE after each reset.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Entombed {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Entombed {
    pub fn new() -> Self {
        Entombed { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Entombed {
    fn id(&self) -> &'static str {
        "entombed"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.read(0xe3);
        self.reward = score - self.score;
        self.score = score;
        let lives = ram.read(0xc7) & 0x03;
        self.terminal = lives == 0;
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
        *self = Entombed::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        let mut actions = vec![Input::Play(Action::Fire)];
        actions.extend([Input::Play(Action::Noop); 5]);
        actions
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Entombed { reward, score, terminal });
