//! Pong (Video Olympics): CPU score at $8D, player score at $8E; the game ends at 21.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Pong {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Pong {
    pub fn new() -> Self {
        Pong { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Pong {
    fn id(&self) -> &'static str {
        "pong"
    }
    fn step(&mut self, ram: &mut Ram) {
        let cpu = ram.read(13);
        let player = ram.read(14);
        let score = player - cpu;
        self.reward = score - self.score;
        self.score = score;
        self.terminal = cpu == 21 || player == 21;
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
        *self = Pong::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x96, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Pong { reward, score, terminal });
