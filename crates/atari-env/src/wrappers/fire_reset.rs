//! SB3's `FireResetEnv`.

use crate::state;
use crate::{Env, EnvError, Step};
use atari2600::state::Persist;

/// Presses FIRE (action 1) and then action 2 after each reset, for games that wait for FIRE
/// to start (Breakout serves the ball on FIRE).
///
/// SB3 returns the observation of the second step even when that step ended the episode and
/// was followed by another reset; this wrapper keeps a copy for that case.
pub struct FireReset<E> {
    inner: E,
    kept: Vec<u8>,
    showing_kept: bool,
}

impl<E: Env> FireReset<E> {
    pub fn new(inner: E) -> Result<Self, EnvError> {
        let meanings = inner.atari().action_meanings();
        if meanings.get(1) != Some(&"FIRE") || meanings.len() < 3 {
            return Err(super::incompatible(
                "FireResetEnv",
                format!(
                    "action 1 must be FIRE and there must be at least 3 actions; the actions \
                     are {}",
                    meanings.join(", ")
                ),
            ));
        }
        let len = inner.obs_len();
        Ok(FireReset { inner, kept: vec![0; len], showing_kept: false })
    }
}

impl<E: Env> Env for FireReset<E> {
    forward_to_inner!(obs_shape, atari, atari_mut, episode, skip_drawing_next_step);

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.showing_kept = false;
        self.inner.reset(seed)?;
        // The observation of the FIRE step is replaced by the next one's.
        self.inner.skip_drawing_next_step();
        if self.inner.step(1)?.done() {
            self.inner.reset(seed)?;
        }
        if self.inner.step(2)?.done() {
            self.kept.copy_from_slice(self.inner.observation());
            self.showing_kept = true;
            self.inner.reset(seed)?;
        }
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        self.showing_kept = false;
        self.inner.step(action)
    }

    fn observation(&mut self) -> &[u8] {
        if self.showing_kept {
            &self.kept
        } else {
            self.inner.observation()
        }
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "FireReset");
        state::save_bytes(out, &self.kept);
        self.showing_kept.save(out);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "FireReset")?;
        state::load_bytes(input, &mut self.kept)?;
        self.showing_kept.load(input)?;
        self.inner.load_state(input)
    }
}
