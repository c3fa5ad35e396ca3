//! Gravitar: six-digit BCD score at $89/$88/$87; $81 is the screen (1: game over, 0: the
//! title, when the lives are the mode's full count), lives are $84 + 1.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Gravitar {
    status: Status,
}

impl Default for Gravitar {
    fn default() -> Self {
        Gravitar { status: Status::with_lives(6) }
    }
}

impl Game for Gravitar {
    fn id(&self) -> &'static str {
        "gravitar"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(9, 8, 7);
        self.status.set_score(score);
        let screen = ram.read(0x81);
        self.status.terminal = screen == 0x01;
        self.status.lives = if screen == 0 { 6 } else { ram.read(0x84) + 1 };
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire); 16]
    }
    fn modes(&self) -> Vec<u32> {
        (0..5).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x80, mode as i32, 10)?;
        self.status.lives = match mode {
            1 => 15,
            3 => 100,
            4 => 25,
            _ => 6,
        };
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Gravitar { status });
