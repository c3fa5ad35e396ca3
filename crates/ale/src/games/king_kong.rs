//! King Kong: BCD score at $83/$82; lives at $EE, the game ending when none are left. The game
//! number kept at $EC counts in steps of two, so mode m is game 2m there.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct KingKong {
    status: Status,
}

impl Default for KingKong {
    fn default() -> Self {
        KingKong { status: Status::with_lives(3) }
    }
}

impl Game for KingKong {
    fn id(&self) -> &'static str {
        "king_kong"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x83, 0x82);
        self.status.set_score(score);
        self.status.lives = ram.read(0xee);
        self.status.terminal = self.status.lives == 0;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop | Action::Fire | Action::Up | Action::Right | Action::Left | Action::Down
        )
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xec, mode as i32 * 2, 2)
    }
}

super::game_state!(KingKong { status });
