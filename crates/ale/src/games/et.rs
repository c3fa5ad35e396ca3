//! E.T.: six-digit BCD score at $E1/$E0/$DF, paid out only between rounds; $E5 counts revivals
//! left and wraps to $FF, so game over is no revivals with the title screen ($80 = 8) showing.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

/// SELECT presses ALE tries before giving up on a mode.
const MODE_ATTEMPTS: usize = 100;

#[derive(Debug, Clone, Default)]
pub struct Et {
    status: Status,
    // ALE keeps this in a `char`: $E5 + 1 wraps to 0 when $E5 is $FF.
    lives: i8,
}

impl Game for Et {
    fn id(&self) -> &'static str {
        "et"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xe1, 0xe0, 0xdf);
        self.status.set_score(score);
        self.lives = (ram.read(0xe5) + 1) as i8;
        let game_state = ram.read(0x80);
        self.status.terminal = self.lives == 0 && game_state == 8;
    }
    fn lives(&self) -> i32 {
        if self.status.terminal {
            0
        } else {
            self.lives as i32
        }
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // The game number at $EA counts from 1; E.T. only sees SELECT held for a long while.
        let current = |ctl: &mut dyn ModeControl| ((ctl.read_ram(0xea) - 1) & 0xff) as u32;
        let mut current_mode = current(ctl);
        let mut attempts = 0;
        while current_mode != mode && attempts < MODE_ATTEMPTS {
            ctl.press_select(25, self);
            current_mode = current(ctl);
            attempts += 1;
        }
        if current_mode != mode {
            return Err(ModeUnreachable);
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Et { status, lives });
