//! Enduro: the reward counts cars passed (from the cars-left counter and the day number);
//! the game ends when $AF reads $FF. No lives. ALE presses FIRE after each reset.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Enduro {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Enduro {
    pub fn new() -> Self {
        Enduro { reward: 0, score: 0, terminal: false }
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
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.read(0xaf) == 0xff;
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
        *self = Enduro::new();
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
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Enduro { reward, score, terminal });
