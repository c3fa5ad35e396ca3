//! Bowling: BCD score at $A1 (low) and $A6 (high); the frame counter at $A4 passes $10 after
//! the tenth frame. No lives.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Bowling {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Bowling {
    pub fn new() -> Self {
        Bowling { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Bowling {
    fn id(&self) -> &'static str {
        "bowling"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xa1, 0xa6);
        self.reward = score - self.score;
        self.score = score;
        let round = ram.read(0xa4);
        self.terminal = round > 0x10;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        0
    }
    fn reset(&mut self) {
        *self = Bowling::new();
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
    fn modes(&self) -> Vec<u32> {
        vec![0, 2, 4]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x02, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Bowling { reward, score, terminal });
