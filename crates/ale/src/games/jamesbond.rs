//! James Bond 007: six-digit BCD score at $DC/$DD/$DE, lives in the low nibble of $86 (plus
//! one); the game is over when none are left and $8C shows the end screen ($68).

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct JamesBond {
    status: Status,
}

impl Default for JamesBond {
    fn default() -> Self {
        JamesBond { status: Status::with_lives(6) }
    }
}

impl Game for JamesBond {
    fn id(&self) -> &'static str {
        "jamesbond"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xdc, 0xdd, 0xde);
        self.status.set_score(score);
        let lives_byte = ram.read(0x86) & 0xf;
        let screen = ram.read(0x8c);
        self.status.terminal = lives_byte == 0 && screen == 0x68;
        self.status.lives = lives_byte + 1;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // $8C holds the mode, or the mode + $48 on the title screen.
        let m = mode as i32;
        let reached = |ctl: &mut dyn ModeControl| {
            let v = ctl.read_ram(0x8c);
            v == m || v == m + 0x48
        };
        let mut presses = 0;
        while !reached(ctl) {
            if presses == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            ctl.press_select(20, self);
            presses += 1;
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(JamesBond { status });
