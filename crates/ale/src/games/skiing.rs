//! Skiing: the elapsed time is minutes at $E8 and BCD centiseconds at $EA/$E9, and each frame's
//! reward is minus the time it added; $91 reads $FF at the finish. FIRE is illegal.

use super::{Game, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Skiing {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl Skiing {
    pub fn new() -> Self {
        Skiing { reward: 0, score: 0, terminal: false }
    }
}

impl Game for Skiing {
    fn id(&self) -> &'static str {
        "skiing"
    }
    fn step(&mut self, ram: &mut Ram) {
        let centiseconds = ram.bcd2(0xea, 0xe9);
        let minutes = ram.read(0xe8);
        let score = minutes * 6000 + centiseconds;
        self.reward = self.score - score;
        self.score = score;
        self.terminal = ram.read(0x91) == 0xff;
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
        *self = Skiing::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Right | Action::Left)
    }
    fn is_legal(&self, a: Action) -> bool {
        !matches!(
            a,
            Action::Fire
                | Action::UpFire
                | Action::DownFire
                | Action::LeftFire
                | Action::RightFire
                | Action::UpLeftFire
                | Action::UpRightFire
                | Action::DownLeftFire
                | Action::DownRightFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Down); 16]
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Skiing { reward, score, terminal });
