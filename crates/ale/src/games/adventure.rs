//! Adventure: no score; the only reward is 1 once the chalice ($B9) reaches the yellow castle,
//! which ends the game, as does being eaten ($E0 = 2). ALE always reports one life.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct Adventure {
    status: Status,
}

/// The game number (0-2) lives in bits 1-2 of $DD.
fn current_mode(ctl: &mut dyn ModeControl) -> u32 {
    ((ctl.read_ram(0xdd) >> 1) & 0x03) as u32
}

impl Game for Adventure {
    fn id(&self) -> &'static str {
        "adventure"
    }
    fn step(&mut self, ram: &mut Ram) {
        let chalice_home = ram.read(0xb9) == 0x12;
        // The reward is never cleared: it stays 1 from the winning frame on, as in ALE.
        if chalice_home {
            self.status.reward = 1;
        }
        let eaten = ram.read(0xe0) == 2;
        self.status.terminal = eaten || chalice_home;
    }
    fn lives(&self) -> i32 {
        1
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
        // SELECT is held for a random number of frames: the game reads it as a repeating key.
        let mut tries = 0;
        while current_mode(ctl) != mode {
            if tries == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            tries += 1;
            let frames = 2 + (ctl.rng_next() % 256) as usize;
            ctl.press_select(frames, self);
            ctl.act(Action::Noop, self);
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Adventure { status });
