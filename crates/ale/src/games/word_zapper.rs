//! Word Zapper: $DC counts down the words left (as a signed byte, from 2), $DE is the BCD time
//! left; both only mean something while the clock at $CF runs, so other frames change nothing.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct WordZapper {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl WordZapper {
    pub fn new() -> Self {
        WordZapper { reward: 0, score: 0, terminal: false }
    }
}

impl Game for WordZapper {
    fn id(&self) -> &'static str {
        "word_zapper"
    }
    fn step(&mut self, ram: &mut Ram) {
        let wall_clock = ram.bcd1(0xcf);
        if wall_clock > 0 {
            let score = 2 - ram.read(0xdc) as u8 as i8 as i32;
            self.reward = score - self.score;
            self.score = score;
            let time_remaining = ram.bcd1(0xde);
            self.terminal = score == 3 || time_remaining == 0;
        }
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        if self.terminal {
            0
        } else {
            1
        }
    }
    fn reset(&mut self) {
        *self = WordZapper::new();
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
        press_select_until(ctl, self, 0xdb, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(WordZapper { reward, score, terminal });
