//! Yars' Revenge: six BCD score digits at $E0-$E2, lives in the high nibble of $9E (zero is
//! the game's end). ALE presses FIRE after each reset; variations are selected at $E3.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, Input, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct YarsRevenge {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl YarsRevenge {
    pub fn new() -> Self {
        YarsRevenge { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for YarsRevenge {
    fn id(&self) -> &'static str {
        "yars_revenge"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xe2, 0xe1, 0xe0);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0x9e) >> 4;
        self.terminal = lives_byte == 0;
        self.lives = lives_byte;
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
            self.lives
        }
    }
    fn reset(&mut self) {
        *self = YarsRevenge::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 0x20, 0x40, 0x60]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // The first press only opens the variation screen.
        ctl.press_select(2, self);
        press_select_until(ctl, self, 0xe3, mode as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(YarsRevenge { reward, score, terminal, lives });
