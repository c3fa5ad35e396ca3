//! Crossbow: six BCD score digits at $8B-$8D (on the title screen $8D shows the variation
//! plus one). Lives are not readable, so only the game-over screen ($E7 = $82) ends it.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone, Default)]
pub struct Crossbow {
    status: Status,
}

impl Game for Crossbow {
    fn id(&self) -> &'static str {
        "crossbow"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x8d, 0x8c, 0x8b);
        self.status.set_score(score);
        self.status.terminal = ram.read(0xe7) == 0x82;
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2, 4, 6]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // The byte shows the variation plus one; the minus one wraps as an unsigned char.
        let current = |ctl: &mut dyn ModeControl| (ctl.read_ram(0x8d) - 1) as u8 as u32;
        let mut presses = 0;
        while current(ctl) != mode {
            if presses == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            ctl.press_select(2, self);
            presses += 1;
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Crossbow { status });
