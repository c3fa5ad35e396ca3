//! Galaxian: six-digit BCD score at $AE/$AD/$AC, which wraps past 999,990 (a drop is read as a
//! wrap, not a loss); bit 7 of $BF is set at game over; $B9 holds the spare ships shown.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

/// The score counter wraps to 0 at this value.
const MAXIMUM_SCORE: i32 = 1_000_000;

#[derive(Debug, Clone)]
pub struct Galaxian {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Galaxian {
    pub fn new() -> Self {
        Galaxian { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Galaxian {
    fn id(&self) -> &'static str {
        "galaxian"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xae, 0xad, 0xac);
        self.reward = score - self.score;
        if self.reward < 0 {
            self.reward = (MAXIMUM_SCORE - self.score) + score;
        }
        self.score = score;
        self.terminal = ram.read(0xbf) & 0x80 != 0;
        if self.terminal {
            self.lives = 0;
        } else {
            self.lives = ram.read(0xb9) + 1;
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
            self.lives
        }
    }
    fn reset(&mut self) {
        *self = Galaxian::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Left
                | Action::Right
                | Action::Fire
                | Action::LeftFire
                | Action::RightFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        (1..=9).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xb3, mode as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Galaxian { reward, score, terminal, lives });
