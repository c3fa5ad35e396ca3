//! Air Raid: six-digit BCD score at $AA/$A9/$A8; the game is over once $A7 (the lives counter)
//! drops to $FF. The mode menu opens on a long SELECT press, so ALE holds it for 20 frames first.

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct AirRaid {
    reward: i32,
    score: i32,
    terminal: bool,
}

impl AirRaid {
    pub fn new() -> Self {
        AirRaid { reward: 0, score: 0, terminal: false }
    }
}

impl Game for AirRaid {
    fn id(&self) -> &'static str {
        "air_raid"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xaa, 0xa9, 0xa8);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = ram.read(0xa7) == 0xff;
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
        *self = AirRaid::new();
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
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(AirRaid { reward, score, terminal });
