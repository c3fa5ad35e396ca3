//! Frogger: a four-digit BCD score at $CE/$CC, lives at $D0, which reads $FF once the last frog
//! is lost. Modes are the one-player variations, stored at $DD as the odd numbers.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Frogger {
    status: Status,
}

impl Default for Frogger {
    fn default() -> Self {
        Frogger { status: Status::with_lives(4) }
    }
}

impl Game for Frogger {
    fn id(&self) -> &'static str {
        "frogger"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xce, 0xcc);
        self.status.set_score(score);
        self.status.lives = ram.read(0xd0);
        self.status.terminal = ram.read(0xd0) == 0xff;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Up | Action::Right | Action::Left | Action::Down)
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // The even variations are for two players.
        press_select_until(ctl, self, 0xdd, 1 + 2 * mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Frogger { status });
