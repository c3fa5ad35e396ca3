//! Mario Bros.: four BCD digits at $8A (low) and $89 (high) count hundreds of points; lives at
//! $87, the game is over at 0.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct MarioBros {
    reward: i32,
    score: i32,
    lives: i32,
    terminal: bool,
}

impl MarioBros {
    pub fn new() -> Self {
        MarioBros { reward: 0, score: 0, lives: 0, terminal: false }
    }
}

impl Game for MarioBros {
    fn id(&self) -> &'static str {
        "mario_bros"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x8a, 0x89) * 100;
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0x87);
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
        *self = MarioBros::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        let mut actions = vec![Input::Play(Action::Noop); 10];
        actions.extend([Input::Play(Action::Fire); 7]);
        actions
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2, 4, 6]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x80, mode as i32, 5)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(MarioBros { reward, score, lives, terminal });
