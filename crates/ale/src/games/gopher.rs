//! Gopher: six-digit BCD score at $B2/$B1/$B0; the low three bits of $B4 are the carrots still
//! planted (one bit each), which serve as lives. ALE presses FIRE after each reset.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

/// Lives for each carrot bit pattern: the number of bits set.
const LIVES_FROM_CARROTS: [i32; 8] = [0, 1, 1, 2, 1, 2, 2, 3];

#[derive(Debug, Clone)]
pub struct Gopher {
    status: Status,
}

impl Default for Gopher {
    fn default() -> Self {
        Gopher { status: Status::with_lives(3) }
    }
}

impl Game for Gopher {
    fn id(&self) -> &'static str {
        "gopher"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xb2, 0xb1, 0xb0);
        self.status.set_score(score);
        let carrots = ram.read(0xb4) & 0x7;
        self.status.terminal = carrots == 0;
        self.status.lives = LIVES_FROM_CARROTS[carrots as usize];
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        ctl.soft_reset(self);
        press_select_until(ctl, self, 0xd3, mode as i32, 5)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Gopher { status });
