//! Ice Hockey: goals are BCD at $8A (ours) and $8B (theirs), the reward is the change in the
//! difference (never above 1); the game ends when the clock at $87:$86 reads 0:00. No lives.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct IceHockey {
    status: Status,
}

impl Default for IceHockey {
    fn default() -> Self {
        IceHockey { status: Status::with_lives(0) }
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
        self.status.reward = (score - self.status.score).min(1);
        self.status.score = score;
        let minutes = ram.read(0x87);
        let seconds = ram.read(0x86);
        self.status.terminal = minutes == 0 && seconds == 0;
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
        select_mode(ctl, self, 0x80, mode as i32, 2)
    }
}

super::game_state!(IceHockey { status });
