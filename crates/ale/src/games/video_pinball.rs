//! Video Pinball: six-digit BCD score at $B0/$B2/$B4; the ball number in $99 counts up from 1
//! (with an extra ball flagged in $A8), so lives are derived from it; bit 0 of $AF is game over.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct VideoPinball {
    status: Status,
}

impl Default for VideoPinball {
    fn default() -> Self {
        VideoPinball { status: Status::with_lives(3) }
    }
}

impl Game for VideoPinball {
    fn id(&self) -> &'static str {
        "video_pinball"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xb0, 0xb2, 0xb4);
        self.status.set_score(score);
        self.status.terminal = ram.read(0xaf) & 0x1 != 0;
        let ball = ram.read(0x99) & 0x7;
        let extra_ball = ram.read(0xa8) & 0x1;
        self.status.lives = 4 + extra_ball - ball;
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
        select_mode(ctl, self, 0xc1, mode as i32, 2)
    }
}

super::game_state!(VideoPinball { status });
