//! Space War: player one's points are two BCD digits at $A7 (the variation number on the title
//! screen); ten points or the ten-minute timer at $80 wrapping to 0 ends the game.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone, Default)]
pub struct SpaceWar {
    status: Status,
}

impl Game for SpaceWar {
    fn id(&self) -> &'static str {
        "space_war"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0xa7);
        self.status.set_score(score);
        let timer = ram.read(0x80);
        self.status.terminal = score == 10 || timer == 0;
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn modes(&self) -> Vec<u32> {
        (6..18).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        let current = |ctl: &mut dyn ModeControl| {
            let v = ctl.read_ram(0xa7);
            10 * (v >> 4) + (v & 15)
        };
        let mut presses = 0;
        while current(ctl) != mode as i32 {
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

super::game_state!(SpaceWar { status });
