//! Journey Escape: the cash is six BCD digits at $90-$92 (the $50000 handed out at the start
//! is not a reward); the game ends when the clock ($95 minutes, $96 seconds) reaches zero.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct JourneyEscape {
    status: Status,
}

impl Default for JourneyEscape {
    fn default() -> Self {
        JourneyEscape { status: Status::with_lives(0) }
    }
}

impl Game for JourneyEscape {
    fn id(&self) -> &'static str {
        "journey_escape"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x92, 0x91, 0x90);
        let reward = score - self.status.score;
        self.status.reward = if reward == 50000 { 0 } else { reward };
        self.status.score = score;
        let minutes = ram.read(0x95);
        let seconds = ram.read(0x96);
        self.status.terminal = minutes == 0 && seconds == 0;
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
}

super::game_state!(JourneyEscape { status });
