//! Backgammon: the board is $80-$9B (borne-off counters at $80 and $8E, the player's pieces
//! negative); the computer uses it as scratch, so a win only counts when both sides add to 15.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct Backgammon {
    status: Status,
}

/// A board cell as a signed count: the player's pieces are stored negative.
fn pieces(ram: &mut Ram, offset: u8) -> i8 {
    ram.read(offset) as u8 as i8
}

impl Game for Backgammon {
    fn id(&self) -> &'static str {
        "backgammon"
    }
    fn step(&mut self, ram: &mut Ram) {
        // ALE counts in signed bytes; the sums wrap as theirs do.
        let player_out = (-(pieces(ram, 0x80) as i32)) as i8;
        let computer_out = pieces(ram, 0x8e);
        let mut player_in: i8 = 0;
        let mut computer_in: i8 = 0;
        for offset in (0x81..=0x8d).chain(0x8f..=0x9b) {
            let p = pieces(ram, offset);
            if p > 0 {
                computer_in = (computer_in as i32 + p as i32) as i8;
            } else if p < 0 {
                player_in = (player_in as i32 - p as i32) as i8;
            }
        }
        let valid = computer_in as i32 + computer_out as i32 == 15
            && player_in as i32 + player_out as i32 == 15;
        if valid {
            if player_out == 15 {
                self.status.terminal = true;
                self.status.reward = 1;
            } else if computer_out == 15 {
                self.status.terminal = true;
                self.status.reward = -1;
            }
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Fire | Action::Right | Action::Left)
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![3]
    }
    fn set_mode(&mut self, _mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // The one supported mode is the cartridge's game 3 (one player, plain rules).
        press_select_until(ctl, self, 0xdc, 3, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
    /// ALE widens the paddle range for this game, so that the cursor reaches every point of the board.
    fn paddle_max(&self) -> Option<i32> {
        Some(1_000_000)
    }
}

super::game_state!(Backgammon { status });
