//! Dark Chambers: a BCD score at $CC/$CF in tens, the level at $D5 and health in the low five
//! bits of $CA. A level that goes down, a score that wraps or no health ends the game.

use super::{Game, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone, Default)]
pub struct DarkChambers {
    status: Status,
    health: i32,
    level: i32,
}

impl Game for DarkChambers {
    fn id(&self) -> &'static str {
        "darkchambers"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.status.reward = 0;
        let level = ram.read(0xd5);
        if level < self.level {
            self.status.terminal = true;
        } else {
            self.level = level;
            let score = ram.bcd2(0xcc, 0xcf) * 10;
            if score < self.status.score {
                self.status.terminal = true;
            } else {
                self.status.set_score(score);
            }
            // The top three bits hold items.
            self.health = ram.read(0xca) & 0x1f;
            if self.health == 0 {
                self.status.terminal = true;
            }
        }
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        // The title animation ignores all input for about eight seconds.
        vec![Input::Play(Action::Noop); 486]
    }
}

super::game_state!(DarkChambers { status, health, level });
