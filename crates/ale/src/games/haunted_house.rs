//! Haunted House: no score, so each match struck (the BCD counter at $82 changing) costs 1 and
//! escaping with the urn ($99 = $44) earns 100; lives are at $96.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct HauntedHouse {
    reward: i32,
    matches: i32,
    lives: i32,
    terminal: bool,
}

impl HauntedHouse {
    pub fn new() -> Self {
        HauntedHouse { reward: 0, matches: 0, lives: 9, terminal: false }
    }
}

impl Game for HauntedHouse {
    fn id(&self) -> &'static str {
        "haunted_house"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.reward = 0;
        // The counter wraps from 99 to 0; any change is one match used.
        let matches = ram.bcd1(0x82);
        if matches != self.matches {
            self.reward -= 1;
            self.matches = matches;
        }
        self.lives = ram.read(0x96);
        let escaped_with_urn = ram.read(0x99) == 0x44;
        if escaped_with_urn {
            self.reward += 100;
        }
        self.terminal = self.lives == 0 || escaped_with_urn;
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
        *self = HauntedHouse::new();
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
        press_select_until(ctl, self, 0xcc, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(HauntedHouse { reward, matches, lives, terminal });
