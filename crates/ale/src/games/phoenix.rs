//! Phoenix: the score is BCD at $C8/$C9 plus one more digit in the high nibble of $C7, in tens;
//! lives are the low bits of $CB and $CC reads $80 at game over.

use super::{Game, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Phoenix {
    status: Status,
}

impl Default for Phoenix {
    fn default() -> Self {
        Phoenix { status: Status::with_lives(5) }
    }
}

impl Game for Phoenix {
    fn id(&self) -> &'static str {
        "phoenix"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.bcd2(0xc8, 0xc9) * 10;
        score += ram.read(0xc7) >> 4;
        score *= 10;
        self.status.set_score(score);
        self.status.terminal = ram.read(0xcc) == 0x80;
        self.status.lives = ram.read(0xcb) & 0x7;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
}

super::game_state!(Phoenix { status });
