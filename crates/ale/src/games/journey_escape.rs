//! Journey Escape: the cash is six BCD digits at $90-$92 (the $50000 handed out at the start
//! is not a reward); the game ends when the clock ($95 minutes, $96 seconds) reaches zero.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct JourneyEscape {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl JourneyEscape {
    pub fn new() -> Self {
        JourneyEscape { reward: 0, score: 0, terminal: false }
    }
}

impl Game for JourneyEscape {
    fn id(&self) -> &'static str {
        "journey_escape"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x92, 0x91, 0x90);
        let reward = score - self.score;
        self.reward = if reward == 50000 { 0 } else { reward };
        self.score = score;
        let minutes = ram.read(0x95);
        let seconds = ram.read(0x96);
        self.terminal = minutes == 0 && seconds == 0;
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
        *self = JourneyEscape::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        !matches!(a, Action::Fire | Action::UpFire)
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(JourneyEscape { reward, score, terminal });
