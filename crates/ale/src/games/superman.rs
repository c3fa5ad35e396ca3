//! Superman: no score; the game clock (BCD seconds $E2, minutes $E3) is the measure, and the
//! one reward, the time left of 99:59, comes when Clark Kent (bit 6 of $9F) is back at the
//! Daily Planet (room pointer $80/$81 = $F2AC), which ends the episode.

use super::{Game, Ram};
use crate::action::Action;

/// 99:59, the clock's limit, in seconds.
const MAX_TIME_IN_SECONDS: i32 = 99 * 60 + 59;

#[derive(Debug, Clone)]
pub struct Superman {
    reward: i32,
    time_in_seconds: i32,
    terminal: bool,
}

impl Superman {
    pub fn new() -> Self {
        Superman { reward: 0, time_in_seconds: 0, terminal: false }
    }
}

impl Game for Superman {
    fn id(&self) -> &'static str {
        "superman"
    }
    fn step(&mut self, ram: &mut Ram) {
        let seconds = ram.bcd1(0xe2);
        let minutes = ram.bcd1(0xe3);
        self.time_in_seconds = minutes * 60 + seconds;
        let low = ram.read(0x80);
        let room_address = low + (ram.read(0x81) << 8);
        let is_clark_kent = ram.read(0x9f) & 0x40 != 0;
        self.terminal = is_clark_kent && room_address == 0xf2ac;
        self.reward = if self.terminal { MAX_TIME_IN_SECONDS - self.time_in_seconds } else { 0 };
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
            1
        }
    }
    fn reset(&mut self) {
        *self = Superman::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Superman { reward, time_in_seconds, terminal });
