//! Tutankham: BCD score at $9C/$9A; the low two bits of $9E are the lives, and the game is over
//! when $9E reads 0 unless $81 reads $84 (still playing out the last life).

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Tutankham {
    status: Status,
}

impl Default for Tutankham {
    fn default() -> Self {
        Tutankham { status: Status::with_lives(3) }
    }
}

impl Game for Tutankham {
    fn id(&self) -> &'static str {
        "tutankham"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x9c, 0x9a);
        self.status.set_score(score);
        let lives_byte = ram.read(0x9e);
        let some_byte = ram.read(0x81);
        self.status.terminal = lives_byte == 0 && some_byte != 0x84;
        self.status.lives = lives_byte & 0x3;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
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
        vec![0, 4, 8, 12]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xab, mode as i32, 2)
    }
}

super::game_state!(Tutankham { status });
