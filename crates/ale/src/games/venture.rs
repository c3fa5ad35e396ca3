//! Venture: four BCD score digits at $C7-$C8 in hundreds, spare lives in the low bits of $C6;
//! the end needs no lives left, the sound byte at $CD at $FF and the death flag (bit 7 of $BF).

use super::{Game, Ram};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct Venture {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Venture {
    pub fn new() -> Self {
        Venture { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for Venture {
    fn id(&self) -> &'static str {
        "venture"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0xc8, 0xc7) * 100;
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xc6);
        let audio_byte = ram.read(0xcd);
        let death_byte = ram.read(0xbf);
        self.terminal = lives_byte == 0 && audio_byte == 0xff && death_byte & 0x80 != 0;
        self.lives = (lives_byte & 0x7) + 1;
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
        *self = Venture::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Venture { reward, score, terminal, lives });
