//! Video Chess: no score; checkmate ($EE = 0 black mated, 1 white mated) is +1 or -1 and ends
//! the game, read only on the player's turn ($E1 = $82) since the computer's search plays
//! moves in RAM. The modes are the computer's first five levels, at $EA.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct VideoChess {
    status: Status,
}

impl Default for VideoChess {
    fn default() -> Self {
        VideoChess { status: Status::with_lives(1) }
    }
}

const TURN_WHITE: i32 = 0x82;
const CHECKMATE_BLACK: i32 = 0x00;
const CHECKMATE_WHITE: i32 = 0x01;

impl Game for VideoChess {
    fn id(&self) -> &'static str {
        "video_chess"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.status.reward = 0;
        if ram.read(0xe1) == TURN_WHITE {
            let checkmate = ram.read(0xee);
            if checkmate == CHECKMATE_BLACK {
                self.status.reward += 1;
                self.status.terminal = true;
            } else if checkmate == CHECKMATE_WHITE {
                self.status.reward -= 1;
                self.status.terminal = true;
            }
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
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
    fn modes(&self) -> Vec<u32> {
        (0..5).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xea, mode as i32, 1)
    }
}

super::game_state!(VideoChess { status });
