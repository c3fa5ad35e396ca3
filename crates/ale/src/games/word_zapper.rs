//! Word Zapper: $DC counts down the words left (as a signed byte, from 2), $DE is the BCD time
//! left; both only mean something while the clock at $CF runs, so other frames change nothing.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone, Default)]
pub struct WordZapper {
    status: Status,
}

impl Game for WordZapper {
    fn id(&self) -> &'static str {
        "word_zapper"
    }
    fn step(&mut self, ram: &mut Ram) {
        let wall_clock = ram.bcd1(0xcf);
        if wall_clock > 0 {
            let score = 2 - ram.read(0xdc) as u8 as i8 as i32;
            self.status.set_score(score);
            let time_remaining = ram.bcd1(0xde);
            self.status.terminal = score == 3 || time_remaining == 0;
        }
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        let mut actions = vec![Input::Play(Action::Noop); 486];
        actions.extend([
            Input::Play(Action::Fire),
            Input::Play(Action::Noop),
            Input::Play(Action::Noop),
        ]);
        actions
    }
    fn modes(&self) -> Vec<u32> {
        (0..24).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xdb, mode as i32, 2)
    }
}

super::game_state!(WordZapper { status });
