//! Hangman: each word is its own episode, since the game cannot be made to draw a new one;
//! the win counters ($EB ours, $EC the computer's) or the move timer at $F1 wrapping end it.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct Hangman {
    reward: i32,
    computer_score: i32,
    player_score: i32,
    terminal: bool,
    /// The move timer this frame and the frame before.
    timer: [i32; 2],
}

impl Hangman {
    pub fn new() -> Self {
        Hangman { reward: 0, computer_score: 0, player_score: 0, terminal: false, timer: [-1, -1] }
    }
}

impl Game for Hangman {
    fn id(&self) -> &'static str {
        "hangman"
    }
    fn step(&mut self, ram: &mut Ram) {
        let computer_score = ram.bcd1(0xec);
        let player_score = ram.bcd1(0xeb);
        self.reward = (player_score - self.player_score) - (computer_score - self.computer_score);
        self.computer_score = computer_score;
        self.player_score = player_score;
        // The timer also reads 0 after a guess or a new game; only $FF then 0 is a time-out.
        self.timer[1] = self.timer[0];
        self.timer[0] = ram.read(0xf1);
        let timed_out = self.timer[0] == 0 && self.timer[1] == 255;
        self.terminal = self.reward != 0 || timed_out;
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
        *self = Hangman::new();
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
        press_select_until(ctl, self, 0xee, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Hangman { reward, computer_score, player_score, terminal, timer });
