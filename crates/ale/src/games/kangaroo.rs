//! Kangaroo: four BCD digits at $A8/$A7 count hundreds of points; the low three bits of $AD
//! are the spare lives, and $AD reads $FF once the game is over.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Kangaroo {
    status: Status,
}

impl Default for Kangaroo {
    fn default() -> Self {
        Kangaroo { status: Status::with_lives(3) }
    }
}

impl Game for Kangaroo {
    fn id(&self) -> &'static str {
        "kangaroo"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xa8, 0xa7) * 100;
        self.status.set_score(score);
        let lives_byte = ram.read(0xad);
        self.status.terminal = lives_byte == 0xff;
        self.status.lives = (lives_byte & 0x7) + 1;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // $BA holds the game number, with bit 7 set at times.
        let m = mode as i32;
        let mut tries = 0;
        loop {
            let current = ctl.read_ram(0xba);
            if current == m || current == m + 0x80 {
                break;
            }
            if tries == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            tries += 1;
            ctl.press_select(2, self);
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Kangaroo { status });
