//! Ice Hockey: goals are BCD at $8A (ours) and $8B (theirs), the reward is the change in the
//! difference (never above 1); the game ends when the clock at $87:$86 reads 0:00. No lives.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct IceHockey {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl IceHockey {
    pub fn new() -> Self {
        IceHockey { reward: 0, score: 0, terminal: false }
    }
}

impl Game for IceHockey {
    fn id(&self) -> &'static str {
        "ice_hockey"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mine = ram.bcd1(0x8a).max(0);
        let theirs = ram.bcd1(0x8b).max(0);
        let score = mine - theirs;
        self.reward = (score - self.score).min(1);
        self.score = score;
        let minutes = ram.read(0x87);
        let seconds = ram.read(0x86);
        self.terminal = minutes == 0 && seconds == 0;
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
        *self = IceHockey::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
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

atari2600::persist_fields!(IceHockey { reward, score, terminal });
