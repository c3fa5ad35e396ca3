//! Skiing: the elapsed time is minutes at $E8 and BCD centiseconds at $EA/$E9, and each frame's
//! reward is minus the time it added; $91 reads $FF at the finish. FIRE is illegal.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Skiing {
    status: Status,
}

impl Default for Skiing {
    fn default() -> Self {
        Skiing { status: Status::with_lives(0) }
    }
}

impl Game for Skiing {
    fn id(&self) -> &'static str {
        "skiing"
    }
    fn step(&mut self, ram: &mut Ram) {
        let centiseconds = ram.bcd2(0xea, 0xe9);
        let minutes = ram.read(0xe8);
        let score = minutes * 6000 + centiseconds;
        self.status.reward = self.status.score - score;
        self.status.score = score;
        self.status.terminal = ram.read(0x91) == 0xff;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Right | Action::Left)
    }
    fn is_legal(&self, a: Action) -> bool {
        !matches!(
            a,
            Action::Fire
                | Action::UpFire
                | Action::DownFire
                | Action::LeftFire
                | Action::RightFire
                | Action::UpLeftFire
                | Action::UpRightFire
                | Action::DownLeftFire
                | Action::DownRightFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Down); 16]
    }
}

super::game_state!(Skiing { status });
