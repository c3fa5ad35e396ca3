//! Asterix: six-digit BCD score at $E0/$DF/$DE, lives in the low nibble of $D3. The game is
//! over on the last life's final death frame, since holding FIRE there would restart it.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Asterix {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Asterix {
    pub fn new() -> Self {
        Asterix { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Asterix {
    fn id(&self) -> &'static str {
        "asterix"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xe0, 0xdf, 0xde);
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xd3) & 0xf;
        let death_counter = ram.read(0xc7);
        self.terminal = death_counter == 0x01 && self.lives == 1;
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
        *self = Asterix::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpRight
                | Action::UpLeft
                | Action::DownRight
                | Action::DownLeft
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Asterix { reward, score, terminal, lives });
