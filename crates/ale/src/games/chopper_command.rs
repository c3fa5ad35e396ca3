//! Chopper Command: BCD score at $EE/$EC in hundreds; lives in the low nibble of $E4. The game
//! counts as started once bit 0 of $C2 (chopper facing right) has been seen.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct ChopperCommand {
    status: Status,
    started: bool,
}

impl Default for ChopperCommand {
    fn default() -> Self {
        ChopperCommand { status: Status::with_lives(3), started: false }
    }
}

impl Game for ChopperCommand {
    fn id(&self) -> &'static str {
        "chopper_command"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xee, 0xec) * 100;
        self.status.set_score(score);
        self.status.lives = ram.read(0xe4) & 0xf;
        self.status.terminal = self.status.lives == 0;
        // The chopper faces left on the title screen and right once play begins.
        self.started |= ram.read(0xc2) & 1 != 0;
    }
    fn is_terminal(&self) -> bool {
        self.started && self.status.terminal
    }
    fn lives(&self) -> i32 {
        self.status.lives
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xe0, mode as i32, 2)
    }
}

super::game_state!(ChopperCommand { status, started });
