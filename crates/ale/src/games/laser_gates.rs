//! Laser Gates: six-digit BCD score at $82/$81/$80; the game is over when $83 reads 0. ALE
//! reports 0 lives throughout, as it finds no lives counter.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct LaserGates {
    status: Status,
}

impl Default for LaserGates {
    fn default() -> Self {
        LaserGates { status: Status::with_lives(0) }
    }
}

impl Game for LaserGates {
    fn id(&self) -> &'static str {
        "laser_gates"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x82, 0x81, 0x80);
        self.status.set_score(score);
        self.status.terminal = ram.read(0x83) == 0x00;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Reset]
    }
}

super::game_state!(LaserGates { status });
