//! Dark Chambers: a BCD score at $CC/$CF in tens, the level at $D5 and health in the low five
//! bits of $CA. A level that goes down, a score that wraps or no health ends the game.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct DarkChambers {
    reward: i32,
    terminal: bool,
    health: i32,
    level: i32,
    score: i32,
}

impl DarkChambers {
    pub fn new() -> Self {
        DarkChambers { reward: 0, terminal: false, health: 0, level: 0, score: 0 }
    }
}

impl Game for DarkChambers {
    fn id(&self) -> &'static str {
        "darkchambers"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.reward = 0;
        let level = ram.read(0xd5);
        if level < self.level {
            self.terminal = true;
        } else {
            self.level = level;
            let score = ram.bcd2(0xcc, 0xcf) * 10;
            if score < self.score {
                self.terminal = true;
            } else {
                self.reward = score - self.score;
                self.score = score;
            }
            // The top three bits hold items.
            self.health = ram.read(0xca) & 0x1f;
            if self.health == 0 {
                self.terminal = true;
            }
        }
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
        *self = DarkChambers::new();
    }
    fn is_minimal(&self, _a: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        // The title animation ignores all input for about eight seconds.
        vec![Input::Play(Action::Noop); 486]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(DarkChambers { reward, terminal, health, level, score });
