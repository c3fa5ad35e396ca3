//! Tennis: games won are at $C5 (ours) and $C6 (theirs), points in the game at $C7/$C8; a change
//! in the games lead is rewarded only when the points lead did not move. A set won ends it.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Tennis {
    status: Status,
    prev_delta_points: i32,
    prev_delta_score: i32,
}

impl Default for Tennis {
    fn default() -> Self {
        Tennis { status: Status::with_lives(0), prev_delta_points: 0, prev_delta_score: 0 }
    }
}

impl Game for Tennis {
    fn id(&self) -> &'static str {
        "tennis"
    }
    fn step(&mut self, ram: &mut Ram) {
        let my_score = ram.read(0xc5);
        let oppt_score = ram.read(0xc6);
        let my_points = ram.read(0xc7);
        let oppt_points = ram.read(0xc8);
        let delta_score = my_score - oppt_score;
        let delta_points = my_points - oppt_points;
        self.status.reward = if self.prev_delta_points != delta_points {
            delta_points - self.prev_delta_points
        } else if self.prev_delta_score != delta_score {
            delta_score - self.prev_delta_score
        } else {
            0
        };
        self.prev_delta_points = delta_points;
        self.prev_delta_score = delta_score;
        self.status.terminal = (my_points >= 6 && delta_points >= 2)
            || (oppt_points >= 6 && -delta_points >= 2)
            || (my_points == 7 || oppt_points == 7);
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn difficulties(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x80, mode as i32, 2)
    }
}

super::game_state!(Tennis { status, prev_delta_points, prev_delta_score });
