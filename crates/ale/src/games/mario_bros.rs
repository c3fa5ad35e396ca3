//! Mario Bros.: four BCD digits at $8A (low) and $89 (high) count hundreds of points; lives at
//! $87, the game is over at 0.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct MarioBros {
    status: Status,
}

impl Default for MarioBros {
    fn default() -> Self {
        MarioBros { status: Status::with_lives(0) }
    }
}

impl Game for MarioBros {
    fn id(&self) -> &'static str {
        "mario_bros"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x8a, 0x89) * 100;
        self.status.set_score(score);
        self.status.lives = ram.read(0x87);
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        let mut actions = vec![Input::Play(Action::Noop); 10];
        actions.extend([Input::Play(Action::Fire); 7]);
        actions
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2, 4, 6]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 5)
    }
}

super::game_state!(MarioBros { status });
