//! Beam Rider: six-digit BCD score at $89/$8A/$8B, lives $85 + 1 (counted once the death
//! animation ends, since the counter blinks), game over when $85 reads $FF. ALE presses RIGHT
//! after each reset.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct BeamRider {
    status: Status,
}

impl Default for BeamRider {
    fn default() -> Self {
        BeamRider { status: Status::with_lives(3) }
    }
}

impl Game for BeamRider {
    fn id(&self) -> &'static str {
        "beam_rider"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(9, 10, 11);
        self.status.set_score(score);
        let new_lives = ram.read(0x85) + 1;
        if new_lives == self.status.lives - 1 {
            if ram.read(0x8c) == 0x01 {
                self.status.lives = new_lives;
            }
        } else {
            self.status.lives = new_lives;
        }
        self.status.terminal = ram.read(5) == 255;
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
}

super::game_state!(BeamRider { status });
