//! Private Eye: six-digit BCD score at $CA/$C9/$C8 (starting at 1000, so the episode's score is
//! counted from there); $C2 is the copyright timer, past 1 only on the end screen. No lives.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct PrivateEye {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl PrivateEye {
    pub fn new() -> Self {
        PrivateEye { reward: 0, score: 1000, terminal: false }
    }
}

impl Game for PrivateEye {
    fn id(&self) -> &'static str {
        "private_eye"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xca, 0xc9, 0xc8);
        self.reward = score - self.score;
        self.score = score;
        let copyright_timer = ram.read(0xc2);
        self.terminal = copyright_timer != 0x00 && copyright_timer != 0x01;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        0
    }
    fn reset(&mut self) {
        *self = PrivateEye::new();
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
        press_select_until(ctl, self, 0x80, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(PrivateEye { reward, score, terminal });
