//! Elevator Action: six-digit BCD score at $89/$88/$87, lives at $83. $81 reads 0 on the start
//! screen, where the lives byte is 0 too, so the game is only over off that screen.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct ElevatorAction {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl ElevatorAction {
    pub fn new() -> Self {
        ElevatorAction { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for ElevatorAction {
    fn id(&self) -> &'static str {
        "elevator_action"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x89, 0x88, 0x87);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0x83);
        let start_screen = ram.read(0x81) == 0x00;
        self.terminal = self.lives == 0 && !start_screen;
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
        *self = ElevatorAction::new();
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire); 16]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(ElevatorAction { reward, score, terminal, lives });
