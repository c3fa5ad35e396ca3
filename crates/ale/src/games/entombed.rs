//! Entombed: the score is the binary row count at $E3; the low two bits of $C7 hold the lives
//! and the game ends at 0. ALE reports one life, and presses FIRE after each reset.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone, Default)]
pub struct Entombed {
    status: Status,
}

impl Game for Entombed {
    fn id(&self) -> &'static str {
        "entombed"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.read(0xe3);
        self.status.set_score(score);
        let lives = ram.read(0xc7) & 0x03;
        self.status.terminal = lives == 0;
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
}

super::game_state!(Entombed { status });
