//! Pong (Video Olympics): CPU score at $8D, player score at $8E; the game ends at 21.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Pong {
    status: Status,
}

impl Default for Pong {
    fn default() -> Self {
        Pong { status: Status::with_lives(0) }
    }
}

impl Game for Pong {
    fn id(&self) -> &'static str {
        "pong"
    }
    fn step(&mut self, ram: &mut Ram) {
        let cpu = ram.read(13);
        let player = ram.read(14);
        let score = player - cpu;
        self.status.set_score(score);
        self.status.terminal = cpu == 21 || player == 21;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x96, mode as i32, 2)
    }
}

super::game_state!(Pong { status });
