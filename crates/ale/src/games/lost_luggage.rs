//! Lost Luggage: six-digit BCD score at $96/$95/$94, lives at $CA; with none left the game is
//! over only once $C8 reads $0A and $A5, $A9 read 0. FIRE is illegal, yet starts each episode.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct LostLuggage {
    status: Status,
}

impl Default for LostLuggage {
    fn default() -> Self {
        LostLuggage { status: Status::with_lives(3) }
    }
}

impl Game for LostLuggage {
    fn id(&self) -> &'static str {
        "lost_luggage"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x96, 0x95, 0x94);
        self.status.set_score(score);
        self.status.lives = ram.read(0xca);
        self.status.terminal = self.status.lives == 0
            && ram.read(0xc8) == 0x0a
            && ram.read(0xa5) == 0x00
            && ram.read(0xa9) == 0x00;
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
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // Modes 0 and 1 are the cartridge's games 1 and 4, whose number $94 holds before play.
        press_select_until(ctl, self, 0x94, 1 + mode as i32 * 3, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(LostLuggage { status });
