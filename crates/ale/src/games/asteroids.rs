//! Asteroids: four BCD digits at $BE/$BD count tens of points (the counter wraps at 100000);
//! the high nibble of $BC holds the lives, and the game ends when it reaches 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Asteroids {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Asteroids {
    pub fn new() -> Self {
        Asteroids { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for Asteroids {
    fn id(&self) -> &'static str {
        "asteroids"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xbe, 0xbd) * 10;
        self.reward = score - self.score;
        if self.reward < 0 {
            self.reward += 100_000;
        }
        self.score = score;
        let byte = ram.read(0xbc);
        self.lives = (byte - (byte & 15)) >> 4;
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
        *self = Asteroids::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpRight
                | Action::UpLeft
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
                | Action::UpRightFire
                | Action::UpLeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        // Games 0-31, then the children's version, which the game numbers $80.
        let mut modes: Vec<u32> = (0..32).collect();
        modes.push(0x80);
        modes
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 3]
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

atari2600::persist_fields!(Asteroids { reward, score, terminal, lives });
