//! Elevator Action: six-digit BCD score at $89/$88/$87, lives at $83. $81 reads 0 on the start
//! screen, where the lives byte is 0 too, so the game is only over off that screen.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct ElevatorAction {
    status: Status,
}

impl Default for ElevatorAction {
    fn default() -> Self {
        ElevatorAction { status: Status::with_lives(4) }
    }
}

impl Game for ElevatorAction {
    fn id(&self) -> &'static str {
        "elevator_action"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x89, 0x88, 0x87);
        self.status.set_score(score);
        self.status.lives = ram.read(0x83);
        let start_screen = ram.read(0x81) == 0x00;
        self.status.terminal = self.status.lives == 0 && !start_screen;
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire); 16]
    }
}

super::game_state!(ElevatorAction { status });
