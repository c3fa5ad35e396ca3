//! Assault: six BCD score digits at $80-$82 and the lives counter at $E5; the game has no
//! separate game-over flag, so it ends when the counter reaches zero.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Assault {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Assault {
    pub fn new() -> Self {
        Assault { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for Assault {
    fn id(&self) -> &'static str {
        "assault"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x82, 0x81, 0x80);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xe5);
        self.terminal = self.lives == 0;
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
        *self = Assault::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Assault { reward, score, terminal, lives });
