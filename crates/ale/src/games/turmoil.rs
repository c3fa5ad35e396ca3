//! Turmoil: the score is BCD $89/$8A plus the binary $D3, all in tens; lives at $B9. The game is
//! over with no lives left once $C5 reads 1. ALE presses FIRE after each reset.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Turmoil {
    status: Status,
}

impl Default for Turmoil {
    fn default() -> Self {
        Turmoil { status: Status::with_lives(4) }
    }
}

impl Game for Turmoil {
    fn id(&self) -> &'static str {
        "turmoil"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.bcd2(0x89, 0x8a);
        score += ram.read(0xd3);
        score *= 10;
        self.status.set_score(score);
        let lives_byte = ram.read(0xb9);
        self.status.terminal = lives_byte == 0 && ram.read(0xc5) == 0x01;
        self.status.lives = lives_byte;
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
                | Action::DownRight
                | Action::DownLeft
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        (0..9).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xea, mode as i32, 2)
    }
}

super::game_state!(Turmoil { status });
