//! Breakout: BCD score at $CD (ones, tens) and $CC (hundreds); lives at $B9. A paddle game.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Breakout {
    reward: i32,
    score: i32,
    terminal: bool,
    started: bool,
    lives: i32,
}

impl Breakout {
    pub fn new() -> Self {
        Breakout { reward: 0, score: 0, terminal: false, started: false, lives: 5 }
    }
}

impl Game for Breakout {
    fn id(&self) -> &'static str {
        "breakout"
    }
    fn step(&mut self, ram: &mut Ram) {
        let x = ram.read(77);
        let y = ram.read(76);
        let score = (x & 0x0f) + 10 * ((x & 0xf0) >> 4) + 100 * (y & 0x0f);
        self.reward = score - self.score;
        self.score = score;
        // The lives byte reads 0 before the game starts, so only count it once it showed 5.
        let lives = ram.read(57);
        if !self.started && lives == 5 {
            self.started = true;
        }
        self.terminal = self.started && lives == 0;
        self.lives = lives;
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
        *self = Breakout::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Right | Action::Left)
    }
    fn modes(&self) -> Vec<u32> {
        (0..12).map(|i| i * 4).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xb2, mode as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Breakout { reward, score, terminal, started, lives });
