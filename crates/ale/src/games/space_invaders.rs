//! Space Invaders: decimal score at $E8/$E6 (wrapping at 10000), lives at $C9, game over when
//! bit 7 of $98 is set or no lives are left.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct SpaceInvaders {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl SpaceInvaders {
    pub fn new() -> Self {
        SpaceInvaders { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for SpaceInvaders {
    fn id(&self) -> &'static str {
        "space_invaders"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xe8, 0xe6);
        self.reward = score - self.score;
        if self.reward < 0 {
            // The score counter wrapped past its maximum.
            self.reward = (10_000 - self.score) + score;
        }
        self.score = score;
        self.lives = ram.read(0xc9);
        let flags = ram.read(0x98);
        self.terminal = flags & 0x80 != 0 || self.lives == 0;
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
        *self = SpaceInvaders::new();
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
        (0..16).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xdc, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(SpaceInvaders { reward, score, terminal, lives });
