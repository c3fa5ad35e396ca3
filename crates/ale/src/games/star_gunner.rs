//! Star Gunner: four score digits in the low nibbles of $83..$86 (digit $A is a blank), in
//! hundreds; lives at $87, which only counts once it has shown 5 (it reads 6 before the start).

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct StarGunner {
    status: Status,
    game_started: bool,
}

impl Default for StarGunner {
    fn default() -> Self {
        StarGunner { status: Status::with_lives(5), game_started: false }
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
        self.status.set_score(score);
        let lives_byte = ram.read(0x87);
        self.status.terminal = lives_byte == 0;
        self.game_started |= lives_byte == 0x05;
        self.status.lives = if self.game_started { lives_byte & 0xf } else { 5 };
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xf4, mode as i32, 15)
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

super::game_state!(StarGunner { status, game_started });
