//! Air Raid: six-digit BCD score at $AA/$A9/$A8; the game is over once $A7 (the lives counter)
//! drops to $FF. The mode menu opens on a long SELECT press, so ALE holds it for 20 frames first.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone, Default)]
pub struct AirRaid {
    status: Status,
}

impl Game for AirRaid {
    fn id(&self) -> &'static str {
        "air_raid"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xaa, 0xa9, 0xa8);
        self.status.set_score(score);
        self.status.terminal = ram.read(0xa7) == 0xff;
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
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::Fire)]
    }
    fn modes(&self) -> Vec<u32> {
        (1..=8).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        ctl.press_select(20, self);
        press_select_until(ctl, self, 0xaa, mode as i32, 10)?;
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(AirRaid { status });
