//! Superman: no score; the game clock (BCD seconds $E2, minutes $E3) is the measure, and the
//! one reward, the time left of 99:59, comes when Clark Kent (bit 6 of $9F) is back at the
//! Daily Planet (room pointer $80/$81 = $F2AC), which ends the episode.

use super::{Game, Ram, Status};
use crate::action::Action;

/// 99:59, the clock's limit, in seconds.
const MAX_TIME_IN_SECONDS: i32 = 99 * 60 + 59;

#[derive(Debug, Clone, Default)]
pub struct Superman {
    status: Status,
    time_in_seconds: i32,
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
        self.status.terminal = is_clark_kent && room_address == 0xf2ac;
        self.status.reward =
            if self.status.terminal { MAX_TIME_IN_SECONDS - self.time_in_seconds } else { 0 };
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
}

super::game_state!(Superman { status, time_in_seconds });
