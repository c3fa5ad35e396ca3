//! Miniature Golf: no score is shown, so each hole pays par minus the strokes it took, from
//! the stroke counter at $87 (which wraps after 99) and the hole number at $AF (0 after the 9th).

use super::{Game, Ram, Status};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone, Default)]
pub struct MiniatureGolf {
    status: Status,
    level_number: i32,
    level_par: i32,
    /// Strokes lost to the counter wrapping around.
    hits: i32,
    left_status: i32,
    hits_at_start_of_level: i32,
}

impl MiniatureGolf {
    fn finish_level(&mut self, level_number: i32) {
        if level_number == self.level_number {
            return;
        }
        let total_hits = self.left_status + self.hits;
        let level_hits = total_hits - self.hits_at_start_of_level;
        if level_hits > 0 {
            self.status.reward = self.level_par - level_hits;
        }
        if level_number == 0 {
            self.status.terminal = true;
        }
        self.level_number = level_number;
        self.hits = 0;
        self.hits_at_start_of_level = self.left_status;
    }
}

impl Game for MiniatureGolf {
    fn id(&self) -> &'static str {
        "miniature_golf"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.status.reward = 0;
        let left_status = ram.bcd1(0x87);
        let right_status = ram.bcd1(0x88);
        let level_number = ram.bcd1(0xaf);
        self.finish_level(level_number);
        if right_status != 0 {
            // Between holes the right counter shows the next hole's par.
            self.level_par = right_status;
        } else {
            if left_status < self.left_status {
                self.hits += self.left_status;
            }
            self.left_status = left_status;
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
}

super::game_state!(MiniatureGolf {
    status,
    level_number,
    level_par,
    hits,
    left_status,
    hits_at_start_of_level
});
