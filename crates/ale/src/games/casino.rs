//! Casino: the chip count is four BCD digits at $95/$8C. In the poker game ($D4 = 3) the
//! episode ends once winnings are paid ($9E = $AA); in the others, when broke or a bet is locked.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::{Action, Input};

#[derive(Debug, Clone, Default)]
pub struct Casino {
    status: Status,
}

impl Game for Casino {
    fn id(&self) -> &'static str {
        "casino"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x95, 0x8c);
        let game_mode = ram.read(0xd4);
        if game_mode == 3 {
            let finished_awarding = ram.read(0x9e) == 0xaa;
            self.status.reward = score - self.status.score;
            self.status.terminal = score > 0 && finished_awarding;
        } else {
            // While input is disabled the reward keeps its last value, as in ALE.
            let input_disabled = ram.read(0xd3) & 0x80 != 0;
            if !input_disabled {
                self.status.reward = score - self.status.score;
            }
            let bet = ram.bcd1(0x9e);
            self.status.terminal = score == 0 || (bet > 0 && input_disabled);
        }
        self.status.score = score;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Up | Action::Down)
    }
    fn starting_actions(&self) -> Vec<Input> {
        let mut actions = vec![Input::Play(Action::Noop); 60];
        actions.extend([Input::Play(Action::Fire), Input::Play(Action::Fire)]);
        actions
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 2, 3]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0xd4, mode as i32, 2)
    }
}

super::game_state!(Casino { status });
