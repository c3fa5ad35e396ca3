//! Video Checkers: no score; the game ends when one side has no pieces left on the board (RAM
//! $80..$A2), worth +1 or -1, reversed in the give-away modes (11..19, stored at $F6 as 17..25).

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct VideoCheckers {
    status: Status,
    /// Set by `set_mode`; as in ALE, `reset` keeps it (unlike ALE, a saved state includes it,
    /// so that a restored game plays on exactly).
    reverse_checkers: bool,
}

impl Game for VideoCheckers {
    fn id(&self) -> &'static str {
        "video_checkers"
    }
    fn step(&mut self, ram: &mut Ram) {
        let (mut black, mut white) = (0u8, 0u8);
        // The board's 32 squares, in four runs of eight.
        for (first, last) in [(0x80u8, 0x87u8), (0x89, 0x90), (0x92, 0x99), (0x9b, 0xa2)] {
            for address in first..=last {
                match ram.read(address) {
                    0x10 | 0x20 => black = black.wrapping_add(1),
                    0x90 | 0xa0 => white = white.wrapping_add(1),
                    _ => {}
                }
            }
        }
        // The reward is kept, not cleared, on frames where the game goes on.
        if black == 0 {
            self.status.reward = if self.reverse_checkers { 1 } else { -1 };
            self.status.terminal = true;
        } else if white == 0 {
            self.status.reward = if self.reverse_checkers { -1 } else { 1 };
            self.status.terminal = true;
        }
    }
    fn reset(&mut self) {
        self.status.reward = 0;
        self.status.terminal = false;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Fire | Action::UpRight | Action::UpLeft | Action::DownRight | Action::DownLeft
        )
    }
    fn modes(&self) -> Vec<u32> {
        (1..=9).chain(11..=19).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        self.reverse_checkers = mode >= 11;
        let stored = if self.reverse_checkers { mode + 6 } else { mode };
        press_select_until(ctl, self, 0xf6, stored as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(VideoCheckers { status, reverse_checkers });
