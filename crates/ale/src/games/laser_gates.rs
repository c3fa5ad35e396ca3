//! Laser Gates: six-digit BCD score at $82/$81/$80; the game is over when $83 reads 0. ALE
//! reports 0 lives throughout, as it finds no lives counter.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct LaserGates {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl LaserGates {
    pub fn new() -> Self {
        LaserGates { reward: 0, score: 0, terminal: false }
    }
}

impl Game for LaserGates {
    fn id(&self) -> &'static str {
        "laser_gates"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x82, 0x81, 0x80);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.read(0x83) == 0x00;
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
        *self = LaserGates::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Reset]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(LaserGates { reward, score, terminal });
