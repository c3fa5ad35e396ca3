//! Turmoil: the score is BCD $89/$8A plus the binary $D3, all in tens; lives at $B9. The game is
//! over with no lives left once $C5 reads 1. ALE presses FIRE after each reset.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct Turmoil {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Turmoil {
    pub fn new() -> Self {
        Turmoil { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for Turmoil {
    fn id(&self) -> &'static str {
        "turmoil"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.bcd2(0x89, 0x8a);
        score += ram.read(0xd3);
        score *= 10;
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0xb9);
        self.terminal = lives_byte == 0 && ram.read(0xc5) == 0x01;
        self.lives = lives_byte;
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
        *self = Turmoil::new();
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
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        (0..9).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xea, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Turmoil { reward, score, terminal, lives });
