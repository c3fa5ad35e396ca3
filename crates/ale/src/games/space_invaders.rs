//! Space Invaders: decimal score at $E8/$E6 (wrapping at 10000), lives at $C9, game over when
//! bit 7 of $98 is set or no lives are left.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct SpaceInvaders {
    status: Status,
}

impl Default for SpaceInvaders {
    fn default() -> Self {
        SpaceInvaders { status: Status::with_lives(3) }
    }
}

impl Game for SpaceInvaders {
    fn id(&self) -> &'static str {
        "space_invaders"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xe8, 0xe6);
        self.status.reward = score - self.status.score;
        if self.status.reward < 0 {
            // The score counter wrapped past its maximum.
            self.status.reward = (10_000 - self.status.score) + score;
        }
        self.status.score = score;
        self.status.lives = ram.read(0xc9);
        let flags = ram.read(0x98);
        self.status.terminal = flags & 0x80 != 0 || self.status.lives == 0;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Left
                | Action::Right
                | Action::Fire
                | Action::LeftFire
                | Action::RightFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        (0..16).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xdc, mode as i32, 2)
    }
}

super::game_state!(SpaceInvaders { status });
