//! Crazy Climber: one decimal digit per byte at $82-$85, in hundreds; the score can drop
//! between buildings, so a negative reward is clipped to 0. Lives at $AA, over at 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct CrazyClimber {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl CrazyClimber {
    pub fn new() -> Self {
        CrazyClimber { reward: 0, score: 0, terminal: false, lives: 5 }
    }
}

impl Game for CrazyClimber {
    fn id(&self) -> &'static str {
        "crazy_climber"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.read(0x82);
        score += 10 * ram.read(0x83);
        score += 100 * ram.read(0x84);
        score += 1000 * ram.read(0x85);
        score *= 100;
        self.reward = (score - self.score).max(0);
        self.score = score;
        self.lives = ram.read(0xaa);
        self.terminal = self.lives == 0;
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
        *self = CrazyClimber::new();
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
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x80, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(CrazyClimber { reward, score, terminal, lives });
