//! Earthworld: the game shows no score, so the number of clues found (BCD at $A7) stands in
//! for it, and finding the tenth clue ends the game.

use super::{Game, Ram};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct Earthworld {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Earthworld {
    pub fn new() -> Self {
        Earthworld { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Earthworld {
    fn id(&self) -> &'static str {
        "earthworld"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0xa7);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = score == 10;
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
            1
        }
    }
    fn reset(&mut self) {
        *self = Earthworld::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Earthworld { reward, score, terminal });
