//! Yars' Revenge: six BCD score digits at $E0-$E2, lives in the high nibble of $9E (zero is
//! the game's end). ALE presses FIRE after each reset; variations are selected at $E3.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct YarsRevenge {
    status: Status,
}

impl Default for YarsRevenge {
    fn default() -> Self {
        YarsRevenge { status: Status::with_lives(4) }
    }
}

impl Game for YarsRevenge {
    fn id(&self) -> &'static str {
        "yars_revenge"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xe2, 0xe1, 0xe0);
        self.status.set_score(score);
        let lives_byte = ram.read(0x9e) >> 4;
        self.status.terminal = lives_byte == 0;
        self.status.lives = lives_byte;
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 0x20, 0x40, 0x60]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // The first press only opens the variation screen.
        ctl.press_select(2, self);
        press_select_until(ctl, self, 0xe3, mode as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(YarsRevenge { status });
