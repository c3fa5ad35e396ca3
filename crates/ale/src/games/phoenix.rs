//! Phoenix: the score is BCD at $C8/$C9 plus one more digit in the high nibble of $C7, in tens;
//! lives are the low bits of $CB and $CC reads $80 at game over.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Phoenix {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Phoenix {
    pub fn new() -> Self {
        Phoenix { reward: 0, score: 0, terminal: false, lives: 5 }
    }
}

impl Game for Phoenix {
    fn id(&self) -> &'static str {
        "phoenix"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.bcd2(0xc8, 0xc9) * 10;
        score += ram.read(0xc7) >> 4;
        score *= 10;
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.read(0xcc) == 0x80;
        self.lives = ram.read(0xcb) & 0x7;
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
        *self = Phoenix::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Phoenix { reward, score, terminal, lives });
