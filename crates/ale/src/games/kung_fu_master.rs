//! Kung-Fu Master: six-digit BCD score at $9A/$99/$98; the low three bits of $9D are the spare
//! lives, and $9D reads $FF once the game is over.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct KungFuMaster {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl KungFuMaster {
    pub fn new() -> Self {
        KungFuMaster { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for KungFuMaster {
    fn id(&self) -> &'static str {
        "kung_fu_master"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0x9a, 0x99, 0x98);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0x9d);
        self.terminal = lives_byte == 0xff;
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
        *self = KungFuMaster::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::DownRight
                | Action::DownLeft
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
                | Action::UpRightFire
                | Action::UpLeftFire
                | Action::DownRightFire
                | Action::DownLeftFire
        )
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(KungFuMaster { reward, score, terminal, lives });
