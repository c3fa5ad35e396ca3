//! Beam Rider: six-digit BCD score at $89/$8A/$8B, lives $85 + 1 (counted once the death
//! animation ends, since the counter blinks), game over when $85 reads $FF. ALE presses RIGHT
//! after each reset.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct BeamRider {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl BeamRider {
    pub fn new() -> Self {
        BeamRider { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for BeamRider {
    fn id(&self) -> &'static str {
        "beam_rider"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(9, 10, 11);
        self.reward = score - self.score;
        self.score = score;
        let new_lives = ram.read(0x85) + 1;
        if new_lives == self.lives - 1 {
            if ram.read(0x8c) == 0x01 {
                self.lives = new_lives;
            }
        } else {
            self.lives = new_lives;
        }
        self.terminal = ram.read(5) == 255;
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
        *self = BeamRider::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::UpRight
                | Action::UpLeft
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Right)]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(BeamRider { reward, score, terminal, lives });
