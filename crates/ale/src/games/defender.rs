//! Defender: six score digits, one per byte in the low nibbles of $9C-$A1 (ones first, $A for
//! a blank); $C2 counts the lives and the game ends when it reaches 0.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Defender {
    status: Status,
}

impl Default for Defender {
    fn default() -> Self {
        Defender { status: Status::with_lives(3) }
    }
}

impl Game for Defender {
    fn id(&self) -> &'static str {
        "defender"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut mult = 1;
        let mut score = 0;
        for digit in 0..6 {
            let mut v = ram.read(0x9c + digit) & 0xf;
            if v == 0xa {
                v = 0;
            }
            score += v * mult;
            mult *= 10;
        }
        self.status.set_score(score);
        self.status.lives = ram.read(0xc2);
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        // Games 1-9, then the easy game the cartridge numbers 16.
        let mut modes: Vec<u32> = (1..10).collect();
        modes.push(16);
        modes
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x9b, mode as i32, 2)
    }
}

super::game_state!(Defender { status });
