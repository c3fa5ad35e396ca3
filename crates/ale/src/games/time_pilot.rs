//! Time Pilot: a four-digit BCD score at $8D/$8F in hundreds, game over when $A0 is non-zero.
//! Spare lives ($8B) are only read while flying ($80 low nibble = 2); elsewhere it is garbage.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct TimePilot {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl TimePilot {
    pub fn new() -> Self {
        TimePilot { reward: 0, score: 0, terminal: false, lives: 5 }
    }
}

impl Game for TimePilot {
    fn id(&self) -> &'static str {
        "time_pilot"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x8d, 0x8f) * 100;
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0x8b) & 0x7;
        let screen_byte = ram.read(0x80) & 0xf;
        self.terminal = ram.read(0xa0) != 0;
        if screen_byte == 2 {
            self.lives = lives_byte + 1;
        }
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
        *self = TimePilot::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(TimePilot { reward, score, terminal, lives });
