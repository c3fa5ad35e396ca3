//! Demon Attack: BCD score at $85/$83/$81, whose power-on garbage $EA/$CD/$AB counts as 0; lives
//! at $F2. Game over is no lives with $F1 = $BD, not on the first frame after a mode change.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct DemonAttack {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
    level_change: bool,
}

impl DemonAttack {
    pub fn new() -> Self {
        DemonAttack { reward: 0, score: 0, terminal: false, lives: 4, level_change: false }
    }
}

impl Game for DemonAttack {
    fn id(&self) -> &'static str {
        "demon_attack"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut score = ram.bcd3(0x85, 0x83, 0x81);
        if ram.read(0x81) == 0xab && ram.read(0x83) == 0xcd && ram.read(0x85) == 0xea {
            score = 0;
        }
        self.reward = score - self.score;
        self.score = score;
        let lives_displayed = ram.read(0xf2);
        let display_flag = ram.read(0xf1);
        self.terminal = lives_displayed == 0 && display_flag == 0xbd && !self.level_change;
        self.lives = lives_displayed + 1;
        self.level_change = false;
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
        *self = DemonAttack::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
                | Action::Right
                | Action::Left
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![1, 3, 5, 7]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xea, mode as i32, 1)?;
        // The first frame of the soft reset must not be taken for a game over.
        self.level_change = true;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(DemonAttack { reward, score, terminal, lives, level_change });
