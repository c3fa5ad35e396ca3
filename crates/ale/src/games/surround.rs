//! Surround: BCD scores at $F6 (computer) and $F7 (player); the reward is the change in their
//! difference, and the first to 10 ends the game. No lives.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct Surround {
    status: Status,
}

impl Game for Surround {
    fn id(&self) -> &'static str {
        "surround"
    }
    fn step(&mut self, ram: &mut Ram) {
        let their_score = ram.bcd1(0xf6);
        let my_score = ram.bcd1(0xf7);
        let score = my_score - their_score;
        self.status.set_score(score);
        self.status.terminal = their_score == 10 || my_score == 10;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Left | Action::Right | Action::Up | Action::Down)
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // $F9 holds the game number, counted from 1.
        press_select_until(ctl, self, 0xf9, mode as i32 + 1, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Surround { status });
