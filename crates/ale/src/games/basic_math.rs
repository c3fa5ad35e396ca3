//! Basic Math: the score (correct answers) is one BCD byte at $84; $86 turns non-zero on the
//! final score screen, which ends the game without missing the last answer's point.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct BasicMath {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl BasicMath {
    pub fn new() -> Self {
        BasicMath { reward: 0, score: 0, terminal: false }
    }
}

impl Game for BasicMath {
    fn id(&self) -> &'static str {
        "basic_math"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0x84);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.bcd1(0x86) != 0;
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
        *self = BasicMath::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop | Action::Fire | Action::Up | Action::Right | Action::Left | Action::Down
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![5, 6, 7, 8]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xc5, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(BasicMath { reward, score, terminal });
