//! Othello: BCD disc counts at $CE (white, ours) and $D0 (black). The cartridge never says the
//! game is over; it stops asking for a move, so 51 frames in a row with $C0 = 0 end it.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct Othello {
    status: Status,
    no_input: i32,
}

impl Game for Othello {
    fn id(&self) -> &'static str {
        "othello"
    }
    fn step(&mut self, ram: &mut Ram) {
        let white = ram.bcd1(0xce);
        let black = ram.bcd1(0xd0);
        let score = white - black;
        self.status.set_score(score);
        if ram.read(0xc0) == 0 {
            self.no_input += 1;
        } else {
            self.no_input = 0;
        }
        self.status.terminal = self.no_input > 50;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpRight
                | Action::UpLeft
                | Action::DownRight
                | Action::DownLeft
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // $DE holds the cartridge's game number, one more than the mode.
        press_select_until(ctl, self, 0xde, mode as i32 + 1, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Othello { status, no_input });
