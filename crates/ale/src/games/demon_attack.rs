//! Demon Attack: BCD score at $85/$83/$81, whose power-on garbage $EA/$CD/$AB counts as 0; lives
//! at $F2. Game over is no lives with $F1 = $BD, not on the first frame after a mode change.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct DemonAttack {
    status: Status,
    level_change: bool,
}

impl Default for DemonAttack {
    fn default() -> Self {
        DemonAttack { status: Status::with_lives(4), level_change: false }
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
        self.status.set_score(score);
        let lives_displayed = ram.read(0xf2);
        let display_flag = ram.read(0xf1);
        self.status.terminal = lives_displayed == 0 && display_flag == 0xbd && !self.level_change;
        self.status.lives = lives_displayed + 1;
        self.level_change = false;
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
}

super::game_state!(DemonAttack { status, level_change });
