//! Asterix: six-digit BCD score at $E0/$DF/$DE, lives in the low nibble of $D3. The game is
//! over on the last life's final death frame, since holding FIRE there would restart it.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Asterix {
    status: Status,
}

impl Default for Asterix {
    fn default() -> Self {
        Asterix { status: Status::with_lives(3) }
    }
}

impl Game for Asterix {
    fn id(&self) -> &'static str {
        "asterix"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xe0, 0xdf, 0xde);
        self.status.set_score(score);
        self.status.lives = ram.read(0xd3) & 0xf;
        let death_counter = ram.read(0xc7);
        self.status.terminal = death_counter == 0x01 && self.status.lives == 1;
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
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
}

super::game_state!(Asterix { status });
