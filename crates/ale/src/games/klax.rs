//! Klax: score, misses, level and mode live in the cartridge's SuperChip RAM (read port
//! $F080-$F0FF); the game ends on too many misses, a full bin ($B3-$CB), or level $99.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Klax {
    status: Status,
    /// The mode byte at $F0EA as the last frame left it. `set_mode` needs it and the console
    /// control can only read the RIOT RAM, so each step reads it first (the read has no side
    /// effect the later ones do not override). Not part of ALE's state; kept across resets.
    mode_seen: i32,
}

impl Default for Klax {
    fn default() -> Self {
        Klax { status: Status::default(), mode_seen: -1 }
    }
}

impl Game for Klax {
    fn id(&self) -> &'static str {
        "klax"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.mode_seen = ram.read_mapped(0xf0ea);
        let mut score = 0;
        for (addr, scale) in [(0xf0b4, 1), (0xf0b5, 100), (0xf0b6, 10_000)] {
            let v = ram.read_mapped(addr);
            score += scale * (10 * (v >> 4) + (v & 0xf));
        }
        self.status.set_score(score);
        let misses = ram.read_mapped(0xf0ee);
        let max_misses = ram.read_mapped(0xf0e9);
        let game_active = ram.read(0xa8) == 4;
        let mut blocks = 0;
        for i in 0..25 {
            let block = ram.read(0xb3 + i);
            if !matches!(block, 0 | 2 | 6 | 10 | 14) {
                blocks += 1;
            }
        }
        let level = ram.read_mapped(0xf09d);
        self.status.terminal = (max_misses > 0 && misses == max_misses)
            || (game_active && blocks == 25)
            || level == 0x99;
    }
    fn reset(&mut self) {
        *self = Klax { mode_seen: self.mode_seen, ..Klax::default() };
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire), Input::Play(Action::Noop)]
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1, 2]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        let mut presses = 0;
        while self.mode_seen != mode as i32 {
            if presses == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            // The press's last frame steps the game, which reads the mode again.
            ctl.press_select(2, self);
            presses += 1;
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Klax { status, mode_seen });
