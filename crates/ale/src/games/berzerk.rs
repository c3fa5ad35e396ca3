//! Berzerk: six-digit BCD score at $DF/$DE/$DD; $DA counts spare lives and wraps to $FF when
//! the last one is lost. Modes are BCD game numbers, and the menu needs 20 idle frames first.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Berzerk {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Berzerk {
    pub fn new() -> Self {
        Berzerk { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Berzerk {
    fn id(&self) -> &'static str {
        "berzerk"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(95, 94, 93);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xda);
        self.terminal = lives_byte == 0xff;
        self.lives = lives_byte + 1;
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
        *self = Berzerk::new();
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
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Berzerk { reward, score, terminal, lives });
