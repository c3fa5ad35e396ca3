//! Robot Tank: the score counts enemy tanks destroyed, $B6 squadrons of 12 plus $B5 tanks;
//! the low nibble of $A8 is the reserve tanks, and the game ends at 0 once $B4 reads $FF.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct RoboTank {
    status: Status,
}

impl Default for RoboTank {
    fn default() -> Self {
        RoboTank { status: Status::with_lives(4) }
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
        self.status.set_score(score);
        let termination_flag = ram.read(0xb4);
        let lives = ram.read(0xa8);
        self.status.terminal = lives == 0 && termination_flag == 0xff;
        self.status.lives = (lives & 0xf) + 1;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
}

super::game_state!(RoboTank { status });
