//! Video Pinball: six-digit BCD score at $B0/$B2/$B4; the ball number in $99 counts up from 1
//! (with an extra ball flagged in $A8), so lives are derived from it; bit 0 of $AF is game over.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct VideoPinball {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl VideoPinball {
    pub fn new() -> Self {
        VideoPinball { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for VideoPinball {
    fn id(&self) -> &'static str {
        "video_pinball"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xb0, 0xb2, 0xb4);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.read(0xaf) & 0x1 != 0;
        let ball = ram.read(0x99) & 0x7;
        let extra_ball = ram.read(0xa8) & 0x1;
        self.lives = 4 + extra_ball - ball;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        if self.terminal {
            0
        } else {
            self.lives
        }
    }
    fn reset(&mut self) {
        *self = VideoPinball::new();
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
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xc1, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(VideoPinball { reward, score, terminal, lives });
