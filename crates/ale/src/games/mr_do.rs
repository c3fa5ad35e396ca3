//! Mr. Do!: four BCD digits at $82/$83 (low byte first) count tens of points; $DB holds the
//! lives and the game is over when $DA reads $40. ALE presses FIRE after each reset.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct MrDo {
    status: Status,
}

impl Default for MrDo {
    fn default() -> Self {
        MrDo { status: Status::with_lives(4) }
    }
}

impl Game for MrDo {
    fn id(&self) -> &'static str {
        "mr_do"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x82, 0x83) * 10;
        self.status.set_score(score);
        self.status.lives = ram.read(0xdb);
        self.status.terminal = ram.read(0xda) == 0x40;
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
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 5)
    }
}

super::game_state!(MrDo { status });
