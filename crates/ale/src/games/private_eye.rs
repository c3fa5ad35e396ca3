//! Private Eye: six-digit BCD score at $CA/$C9/$C8 (starting at 1000, so the episode's score is
//! counted from there); $C2 is the copyright timer, past 1 only on the end screen. No lives.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct PrivateEye {
    status: Status,
}

impl Default for PrivateEye {
    fn default() -> Self {
        PrivateEye { status: Status::with_lives(0).scoring_from(1000) }
    }
}

impl Game for PrivateEye {
    fn id(&self) -> &'static str {
        "private_eye"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xca, 0xc9, 0xc8);
        self.status.set_score(score);
        let copyright_timer = ram.read(0xc2);
        self.status.terminal = copyright_timer != 0x00 && copyright_timer != 0x01;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Up)]
    }
    fn modes(&self) -> Vec<u32> {
        (0..5).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 2)
    }
}

super::game_state!(PrivateEye { status });
