//! Asteroids: four BCD digits at $BE/$BD count tens of points (the counter wraps at 100000);
//! the high nibble of $BC holds the lives, and the game ends when it reaches 0.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Asteroids {
    status: Status,
}

impl Default for Asteroids {
    fn default() -> Self {
        Asteroids { status: Status::with_lives(4) }
    }
}

impl Game for Asteroids {
    fn id(&self) -> &'static str {
        "asteroids"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xbe, 0xbd) * 10;
        self.status.reward = score - self.status.score;
        if self.status.reward < 0 {
            self.status.reward += 100_000;
        }
        self.status.score = score;
        let byte = ram.read(0xbc);
        self.status.lives = (byte - (byte & 15)) >> 4;
        self.status.terminal = self.status.lives == 0;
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
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
                | Action::UpRightFire
                | Action::UpLeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        // Games 0-31, then the children's version, which the game numbers $80.
        let mut modes: Vec<u32> = (0..32).collect();
        modes.push(0x80);
        modes
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 2)
    }
}

super::game_state!(Asteroids { status });
