//! King Kong: BCD score at $83/$82; lives at $EE, the game ending when none are left. The game
//! number kept at $EC counts in steps of two, so mode m is game 2m there.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct KingKong {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl KingKong {
    pub fn new() -> Self {
        KingKong { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for KingKong {
    fn id(&self) -> &'static str {
        "king_kong"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x83, 0x82);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xee);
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
        *self = KingKong::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop | Action::Fire | Action::Up | Action::Right | Action::Left | Action::Down
        )
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xec, mode as i32 * 2, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(KingKong { reward, score, terminal, lives });
