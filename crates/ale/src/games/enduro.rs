//! Enduro: the reward counts cars passed (from the cars-left counter and the day number);
//! the game ends when $AF reads $FF. No lives. ALE presses FIRE after each reset.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Enduro {
    status: Status,
}

impl Default for Enduro {
    fn default() -> Self {
        Enduro { status: Status::with_lives(0) }
    }
}

impl Game for Enduro {
    fn id(&self) -> &'static str {
        "enduro"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = 0;
        let level = ram.read(0xad);
        if level != 0 {
            let left = ram.bcd2(0xab, 0xac);
            // Day 1 asks for 200 cars, every later day for 300.
            let passed = if level == 1 { 200 - left } else { 300 - left };
            if level >= 2 {
                score = 200 + (level - 2) * 300;
            }
            score += passed;
        }
        self.status.set_score(score);
        self.status.terminal = ram.read(0xaf) == 0xff;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::DownRight
                | Action::DownLeft
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
}

super::game_state!(Enduro { status });
