//! Pooyan: six-digit BCD score at $8A/$89/$88; the low three bits of $96 are the spare lives,
//! and the game is over when $96 reads 0 while $98 reads 5.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Pooyan {
    status: Status,
}

impl Default for Pooyan {
    fn default() -> Self {
        Pooyan { status: Status::with_lives(3) }
    }
}

impl Game for Pooyan {
    fn id(&self) -> &'static str {
        "pooyan"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x8a, 0x89, 0x88);
        self.status.set_score(score);
        let lives_byte = ram.read(0x96);
        let some_byte = ram.read(0x98);
        self.status.terminal = lives_byte == 0x0 && some_byte == 0x05;
        self.status.lives = (lives_byte & 0x7) + 1;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Down
                | Action::UpFire
                | Action::DownFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0x0a, 0x1e, 0x32, 0x46]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // ALE always presses SELECT once before looking at the mode.
        ctl.press_select(2, self);
        press_select_until(ctl, self, 0xbd, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Pooyan { status });
