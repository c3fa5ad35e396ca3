//! Settings for a ROM ALE does not know (run only with `--allow-unknown-rom`): no reward, no
//! lives, never terminal, every action allowed. It has no state, so it saves nothing and
//! boxing it allocates nothing (the emulator holds one while a game sets its mode).

use super::{Game, GameBase, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Copy, Default)]
pub struct Unknown;

/// What an unknown ROM reports, always.
static STATUS: Status = Status::with_lives(0);

impl GameBase for Unknown {
    fn status(&self) -> &Status {
        &STATUS
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(Unknown)
    }
    fn power_on(&mut self) {}
}

impl Game for Unknown {
    fn id(&self) -> &'static str {
        "unknown"
    }
    fn step(&mut self, _: &mut Ram) {}
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
}

atari2600::persist_fields!(Unknown {});
