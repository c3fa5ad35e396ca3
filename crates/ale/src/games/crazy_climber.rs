//! Crazy Climber: one decimal digit per byte at $82-$85, in hundreds; the score can drop
//! between buildings, so a negative reward is clipped to 0. Lives at $AA, over at 0.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct CrazyClimber {
    status: Status,
}

impl Default for CrazyClimber {
    fn default() -> Self {
        CrazyClimber { status: Status::with_lives(5) }
    }
}

impl Game for CrazyClimber {
    fn id(&self) -> &'static str {
        "crazy_climber"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.read(0x82);
        score += 10 * ram.read(0x83);
        score += 100 * ram.read(0x84);
        score += 1000 * ram.read(0x85);
        score *= 100;
        self.status.reward = (score - self.status.score).max(0);
        self.status.score = score;
        self.status.lives = ram.read(0xaa);
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpRight
                | Action::UpLeft
                | Action::DownRight
                | Action::DownLeft
        )
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 2)
    }
}

super::game_state!(CrazyClimber { status });
