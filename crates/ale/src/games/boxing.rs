//! Boxing: each boxer's points are two BCD digits ($92 ours, $93 theirs), $C0 meaning a
//! knock-out; the reward is the point difference. The bout ends on a KO or when the clock runs out.

use super::{Game, Ram, Status};
use crate::action::{Action, ALL_ACTIONS};

#[derive(Debug, Clone)]
pub struct Boxing {
    status: Status,
}

impl Default for Boxing {
    fn default() -> Self {
        Boxing { status: Status::with_lives(0) }
    }
}

impl Game for Boxing {
    fn id(&self) -> &'static str {
        "boxing"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut mine = ram.bcd1(0x92);
        let mut theirs = ram.bcd1(0x93);
        if ram.read(0x92) == 0xc0 {
            mine = 100;
        }
        if ram.read(0x93) == 0xc0 {
            theirs = 100;
        }
        let score = mine - theirs;
        self.status.set_score(score);
        if mine == 100 || theirs == 100 {
            self.status.terminal = true;
        } else {
            let minutes = ram.read(0x90) >> 4;
            let seconds = (ram.read(0x91) & 0xf) + (ram.read(0x91) >> 4) * 10;
            self.status.terminal = minutes == 0 && seconds == 0;
        }
    }
    fn is_minimal(&self, a: Action) -> bool {
        ALL_ACTIONS.contains(&a)
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1, 2, 3]
    }
}

super::game_state!(Boxing { status });
