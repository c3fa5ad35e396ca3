//! Freeway: the crossings are two BCD digits at $E7 (RAM 103); a reward is one per crossing,
//! clamped so the score's reset reads as nothing. The timer's end sets RAM 22 to 1.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Freeway {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Freeway {
    pub fn new() -> Self {
        Freeway { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Freeway {
    fn id(&self) -> &'static str {
        "freeway"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(103);
        self.reward = (score - self.score).clamp(0, 1);
        self.score = score;
        self.terminal = ram.read(22) == 1;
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
        *self = Freeway::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Up | Action::Down)
    }
    fn modes(&self) -> Vec<u32> {
        (0..8).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x80, mode as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Freeway { reward, score, terminal });
