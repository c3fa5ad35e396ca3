//! Mr. Do!: four BCD digits at $82/$83 (low byte first) count tens of points; $DB holds the
//! lives and the game is over when $DA reads $40. ALE presses FIRE after each reset.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct MrDo {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl MrDo {
    pub fn new() -> Self {
        MrDo { reward: 0, score: 0, terminal: false, lives: 4 }
    }
}

impl Game for MrDo {
    fn id(&self) -> &'static str {
        "mr_do"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x82, 0x83) * 10;
        self.reward = score - self.score;
        self.score = score;
        self.lives = ram.read(0xdb);
        self.terminal = ram.read(0xda) == 0x40;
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
        *self = MrDo::new();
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
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
        )
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0x80, mode as i32, 5)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(MrDo { reward, score, terminal, lives });
