//! Chopper Command: BCD score at $EE/$EC in hundreds; lives in the low nibble of $E4. The game
//! counts as started once bit 0 of $C2 (chopper facing right) has been seen.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct ChopperCommand {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
    started: bool,
}

impl ChopperCommand {
    pub fn new() -> Self {
        ChopperCommand { reward: 0, score: 0, terminal: false, lives: 3, started: false }
    }
}

impl Game for ChopperCommand {
    fn id(&self) -> &'static str {
        "chopper_command"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xee, 0xec) * 100;
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xe4) & 0xf;
        self.terminal = self.lives == 0;
        // The chopper faces left on the title screen and right once play begins.
        self.started |= ram.read(0xc2) & 1 != 0;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.started && self.terminal
    }
    fn lives(&self) -> i32 {
        self.lives
    }
    fn reset(&mut self) {
        *self = ChopperCommand::new();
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
        press_select_until(ctl, self, 0xe0, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(ChopperCommand { reward, score, terminal, lives, started });
