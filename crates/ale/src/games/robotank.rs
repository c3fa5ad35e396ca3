//! Robot Tank: the score counts enemy tanks destroyed, $B6 squadrons of 12 plus $B5 tanks;
//! the low nibble of $A8 is the reserve tanks, and the game ends at 0 once $B4 reads $FF.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct RoboTank {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl RoboTank {
    pub fn new() -> Self {
        RoboTank { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for RoboTank {
    fn id(&self) -> &'static str {
        "robotank"
    }
    fn step(&mut self, ram: &mut Ram) {
        let dead_squadrons = ram.read(0xb6);
        let dead_tanks = ram.read(0xb5);
        let score = dead_squadrons * 12 + dead_tanks;
        self.reward = score - self.score;
        self.score = score;
        let termination_flag = ram.read(0xb4);
        let lives = ram.read(0xa8);
        self.terminal = lives == 0 && termination_flag == 0xff;
        self.lives = (lives & 0xf) + 1;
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
        *self = RoboTank::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(RoboTank { reward, score, terminal, lives });
