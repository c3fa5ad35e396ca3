//! Tennis: games won are at $C5 (ours) and $C6 (theirs), points in the game at $C7/$C8; a change
//! in the games lead is rewarded only when the points lead did not move. A set won ends it.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Tennis {
    reward: i32,
    prev_delta_points: i32,
    prev_delta_score: i32,
    terminal: bool,
}

impl Tennis {
    pub fn new() -> Self {
        Tennis { reward: 0, prev_delta_points: 0, prev_delta_score: 0, terminal: false }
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
        self.reward = if self.prev_delta_points != delta_points {
            delta_points - self.prev_delta_points
        } else if self.prev_delta_score != delta_score {
            delta_score - self.prev_delta_score
        } else {
            0
        };
        self.prev_delta_points = delta_points;
        self.prev_delta_score = delta_score;
        self.terminal = (my_points >= 6 && delta_points >= 2)
            || (oppt_points >= 6 && -delta_points >= 2)
            || (my_points == 7 || oppt_points == 7);
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        0
    }
    fn reset(&mut self) {
        *self = Tennis::new();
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
        press_select_until(ctl, self, 0x80, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Tennis { reward, prev_delta_points, prev_delta_score, terminal });
