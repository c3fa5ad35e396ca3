//! Up'n Down: six-digit BCD score at $82/$81/$80, lives in the low nibble of $86 (plus one);
//! the game is over when none are left and the death timer at $94 has run past $40.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct UpNDown {
    status: Status,
}

impl Default for UpNDown {
    fn default() -> Self {
        UpNDown { status: Status::with_lives(5) }
    }
}

impl Game for UpNDown {
    fn id(&self) -> &'static str {
        "up_n_down"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x82, 0x81, 0x80);
        self.status.set_score(score);
        let lives_byte = ram.read(0x86) & 0xf;
        let death_timer = ram.read(0x94);
        self.status.terminal = death_timer > 0x40 && lives_byte == 0;
        self.status.lives = lives_byte + 1;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Down
                | Action::UpFire
                | Action::DownFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
}

super::game_state!(UpNDown { status });
