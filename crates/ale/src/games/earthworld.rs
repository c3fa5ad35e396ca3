//! Earthworld: the game shows no score, so the number of clues found (BCD at $A7) stands in
//! for it, and finding the tenth clue ends the game.

use super::{Game, Ram, Status};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone, Default)]
pub struct Earthworld {
    status: Status,
}

impl Game for Earthworld {
    fn id(&self) -> &'static str {
        "earthworld"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0xa7);
        self.status.set_score(score);
        self.status.terminal = score == 10;
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
}

super::game_state!(Earthworld { status });
