//! Breakout: BCD score at $CD (ones, tens) and $CC (hundreds); lives at $B9. A paddle game.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Breakout {
    status: Status,
    started: bool,
}

impl Default for Breakout {
    fn default() -> Self {
        Breakout { status: Status::with_lives(5), started: false }
    }
}

impl Game for Breakout {
    fn id(&self) -> &'static str {
        "breakout"
    }
    fn step(&mut self, ram: &mut Ram) {
        let x = ram.read(77);
        let y = ram.read(76);
        let score = (x & 0x0f) + 10 * ((x & 0xf0) >> 4) + 100 * (y & 0x0f);
        self.status.set_score(score);
        // The lives byte reads 0 before the game starts, so only count it once it showed 5.
        let lives = ram.read(57);
        if !self.started && lives == 5 {
            self.started = true;
        }
        self.status.terminal = self.started && lives == 0;
        self.status.lives = lives;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Right | Action::Left)
    }
    fn modes(&self) -> Vec<u32> {
        (0..12).map(|i| i * 4).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xb2, mode as i32, 1)
    }
}

super::game_state!(Breakout { status, started });
