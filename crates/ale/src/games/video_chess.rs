//! Video Chess: no score; checkmate ($EE = 0 black mated, 1 white mated) is +1 or -1 and ends
//! the game, read only on the player's turn ($E1 = $82) since the computer's search plays
//! moves in RAM. The modes are the computer's first five levels, at $EA.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct VideoChess {
    reward: i32,
    terminal: bool,
    lives: i32,
}

impl VideoChess {
    pub fn new() -> Self {
        VideoChess { reward: 0, terminal: false, lives: 1 }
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
        self.reward = 0;
        if ram.read(0xe1) == TURN_WHITE {
            let checkmate = ram.read(0xee);
            if checkmate == CHECKMATE_BLACK {
                self.reward += 1;
                self.terminal = true;
            } else if checkmate == CHECKMATE_WHITE {
                self.reward -= 1;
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
            self.lives
        }
    }
    fn reset(&mut self) {
        *self = VideoChess::new();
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
        press_select_until(ctl, self, 0xea, mode as i32, 1)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(VideoChess { reward, terminal, lives });
