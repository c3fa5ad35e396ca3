//! Berzerk: six-digit BCD score at $DF/$DE/$DD; $DA counts spare lives and wraps to $FF when
//! the last one is lost. Modes are BCD game numbers, and the menu needs 20 idle frames first.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Berzerk {
    status: Status,
}

impl Default for Berzerk {
    fn default() -> Self {
        Berzerk { status: Status::with_lives(3) }
    }
}

impl Game for Berzerk {
    fn id(&self) -> &'static str {
        "berzerk"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(95, 94, 93);
        self.status.set_score(score);
        let lives_byte = ram.read(0xda);
        self.status.terminal = lives_byte == 0xff;
        self.status.lives = lives_byte + 1;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        let mut modes: Vec<u32> = (1..=9).collect();
        modes.extend([0x10, 0x11, 0x12]);
        modes
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        for _ in 0..20 {
            ctl.act(Action::Noop, self);
        }
        press_select_until(ctl, self, 0x80, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Berzerk { status });
