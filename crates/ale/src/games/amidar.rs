//! Amidar: six-digit BCD score at $D9/$DA/$DB; the low nibble of $D6 counts the lives, and $D6
//! reads exactly $80 once the last one is gone (the game takes a frame to restart itself).

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Amidar {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Amidar {
    pub fn new() -> Self {
        Amidar { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Amidar {
    fn id(&self) -> &'static str {
        "amidar"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xd9, 0xda, 0xdb);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xd6);
        self.terminal = lives_byte == 0x80;
        self.lives = lives_byte & 0xf;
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
        *self = Amidar::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 3]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Amidar { reward, score, terminal, lives });
