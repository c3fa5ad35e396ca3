//! Bank Heist: six BCD score digits at $D8-$DA, lives at $D5. The lives byte alone reads 0
//! while the last car still drives, so the end also waits for the death timer at $CE.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct BankHeist {
    status: Status,
}

impl Default for BankHeist {
    fn default() -> Self {
        BankHeist { status: Status::with_lives(5) }
    }
}

impl Game for BankHeist {
    fn id(&self) -> &'static str {
        "bank_heist"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xda, 0xd9, 0xd8);
        self.status.set_score(score);
        let death_timer = ram.read(0xce);
        self.status.lives = ram.read(0xd5);
        self.status.terminal = death_timer == 0x01 && self.status.lives == 0x00;
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn modes(&self) -> Vec<u32> {
        (0..8).map(|i| i * 4).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 1)
    }
}

super::game_state!(BankHeist { status });
