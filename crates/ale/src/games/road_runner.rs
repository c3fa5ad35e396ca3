//! Road Runner: four score digits in the low nibbles of $C9..$CC (digit $A is a blank), in
//! hundreds; spare lives in the low bits of $C4. The last death ends the game once the
//! bird's velocities at $B9/$BD show the death animation.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct RoadRunner {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl RoadRunner {
    pub fn new() -> Self {
        RoadRunner { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for RoadRunner {
    fn id(&self) -> &'static str {
        "road_runner"
    }
    fn step(&mut self, ram: &mut Ram) {
        let (mut score, mut mult) = (0, 1);
        for digit in 0..4 {
            let mut value = ram.read(0xc9 + digit) & 0xf;
            if value == 0xa {
                value = 0;
            }
            score += mult * value;
            mult *= 10;
        }
        score *= 100;
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xc4) & 0x7;
        let y_vel = ram.read(0xb9);
        let x_vel_death = ram.read(0xbd);
        self.terminal = lives_byte == 0 && (y_vel != 0 || x_vel_death != 0);
        self.lives = lives_byte + 1;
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
        *self = RoadRunner::new();
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(RoadRunner { reward, score, terminal, lives });
