//! Haunted House: no score, so each match struck (the BCD counter at $82 changing) costs 1 and
//! escaping with the urn ($99 = $44) earns 100; lives are at $96.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct HauntedHouse {
    status: Status,
    matches: i32,
}

impl Default for HauntedHouse {
    fn default() -> Self {
        HauntedHouse { status: Status::with_lives(9), matches: 0 }
    }
}

impl Game for HauntedHouse {
    fn id(&self) -> &'static str {
        "haunted_house"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.status.reward = 0;
        // The counter wraps from 99 to 0; any change is one match used.
        let matches = ram.bcd1(0x82);
        if matches != self.matches {
            self.status.reward -= 1;
            self.matches = matches;
        }
        self.status.lives = ram.read(0x96);
        let escaped_with_urn = ram.read(0x99) == 0x44;
        if escaped_with_urn {
            self.status.reward += 100;
        }
        self.status.terminal = self.status.lives == 0 || escaped_with_urn;
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        (0..9).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xcc, mode as i32, 2)
    }
}

super::game_state!(HauntedHouse { status, matches });
