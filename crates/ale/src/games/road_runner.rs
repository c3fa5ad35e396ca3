//! Road Runner: four score digits in the low nibbles of $C9..$CC (digit $A is a blank), in
//! hundreds; spare lives in the low bits of $C4. The last death ends the game once the
//! bird's velocities at $B9/$BD show the death animation.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct RoadRunner {
    status: Status,
}

impl Default for RoadRunner {
    fn default() -> Self {
        RoadRunner { status: Status::with_lives(3) }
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
        self.status.set_score(score);
        let lives_byte = ram.read(0xc4) & 0x7;
        let y_vel = ram.read(0xb9);
        let x_vel_death = ram.read(0xbd);
        self.status.terminal = lives_byte == 0 && (y_vel != 0 || x_vel_death != 0);
        self.status.lives = lives_byte + 1;
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
}

super::game_state!(RoadRunner { status });
