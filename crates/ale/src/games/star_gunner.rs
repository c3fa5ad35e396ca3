//! Star Gunner: four score digits in the low nibbles of $83..$86 (digit $A is a blank), in
//! hundreds; lives at $87, which only counts once it has shown 5 (it reads 6 before the start).

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct StarGunner {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
    game_started: bool,
}

impl StarGunner {
    pub fn new() -> Self {
        StarGunner { reward: 0, score: 0, terminal: false, lives: 5, game_started: false }
    }
}

impl Game for StarGunner {
    fn id(&self) -> &'static str {
        "star_gunner"
    }
    fn step(&mut self, ram: &mut Ram) {
        let lower = digit(ram, 0x83);
        let middle = digit(ram, 0x84);
        let higher = digit(ram, 0x85);
        let digit_4 = digit(ram, 0x86);
        let score = (lower + 10 * middle + 100 * higher + 1000 * digit_4) * 100;
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0x87);
        self.terminal = lives_byte == 0;
        self.game_started |= lives_byte == 0x05;
        self.lives = if self.game_started { lives_byte & 0xf } else { 5 };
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
        *self = StarGunner::new();
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xf4, mode as i32, 15)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

/// One score digit; $A is a blank.
fn digit(ram: &mut Ram, offset: u8) -> i32 {
    let d = ram.read(offset) & 0x0f;
    if d == 10 {
        0
    } else {
        d
    }
}

atari2600::persist_fields!(StarGunner { reward, score, terminal, lives, game_started });
