//! Pitfall!: six-digit BCD score at $D7/$D6/$D5, starting at 2000; the high nibble of $80 is
//! the lives as a bit pattern ($A, $8, $0), and the game is over at $0 once $9E is non-zero.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Pitfall {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Pitfall {
    pub fn new() -> Self {
        Pitfall { reward: 0, score: 2000, terminal: false, lives: 3 }
    }
}

impl Game for Pitfall {
    fn id(&self) -> &'static str {
        "pitfall"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xd7, 0xd6, 0xd5);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0x80) >> 4;
        let logo_timer = ram.read(0x9e);
        self.terminal = lives_byte == 0 && logo_timer != 0;
        self.lives = match lives_byte {
            0xa => 3,
            0x8 => 2,
            _ => 1,
        };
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
        *self = Pitfall::new();
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Up)]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Pitfall { reward, score, terminal, lives });
