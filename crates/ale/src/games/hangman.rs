//! Hangman: each word is its own episode, since the game cannot be made to draw a new one;
//! the win counters ($EB ours, $EC the computer's) or the move timer at $F1 wrapping end it.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct Hangman {
    status: Status,
    computer_score: i32,
    player_score: i32,
    /// The move timer this frame and the frame before.
    timer: [i32; 2],
}

impl Default for Hangman {
    fn default() -> Self {
        Hangman { status: Status::default(), computer_score: 0, player_score: 0, timer: [-1, -1] }
    }
}

impl Game for Hangman {
    fn id(&self) -> &'static str {
        "hangman"
    }
    fn step(&mut self, ram: &mut Ram) {
        let computer_score = ram.bcd1(0xec);
        let player_score = ram.bcd1(0xeb);
        self.status.reward =
            (player_score - self.player_score) - (computer_score - self.computer_score);
        self.computer_score = computer_score;
        self.player_score = player_score;
        // The timer also reads 0 after a guess or a new game; only $FF then 0 is a time-out.
        self.timer[1] = self.timer[0];
        self.timer[0] = ram.read(0xf1);
        let timed_out = self.timer[0] == 0 && self.timer[1] == 255;
        self.status.terminal = self.status.reward != 0 || timed_out;
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xee, mode as i32, 2)
    }
}

super::game_state!(Hangman { status, computer_score, player_score, timer });
