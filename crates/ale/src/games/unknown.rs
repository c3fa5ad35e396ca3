//! Settings for a ROM ALE does not know (run only with `--allow-unknown-rom`): no reward, no
//! lives, never terminal, every action allowed.

use super::{Game, Ram};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct Unknown;

impl Game for Unknown {
    fn id(&self) -> &'static str {
        "unknown"
    }
    fn step(&mut self, _: &mut Ram) {}
    fn reward(&self) -> i32 {
        0
    }
    fn is_terminal(&self) -> bool {
        false
    }
    fn lives(&self) -> i32 {
        0
    }
    fn reset(&mut self) {}
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

impl atari2600::state::Persist for Unknown {
    fn save(&self, _: &mut Vec<u8>) {}
    fn load(&mut self, _: &mut &[u8]) -> Result<(), atari2600::state::StateError> {
        Ok(())
    }
}
