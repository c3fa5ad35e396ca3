//! SB3's `NoopResetEnv`.

use crate::state;
use crate::{Env, EnvError, Step};

/// Starts each episode with a random number (1 to `noop_max`) of no-op steps, drawn from the
/// base env's `np_random` as SB3 draws it, so that episodes do not all start alike.
pub struct NoopReset<E> {
    inner: E,
    noop_max: u32,
}

impl<E: Env> NoopReset<E> {
    pub fn new(inner: E, noop_max: u32) -> Result<Self, EnvError> {
        if noop_max == 0 {
            return Err(super::incompatible("NoopResetEnv", "noop_max must be at least 1"));
        }
        if inner.atari().action_meanings().first() != Some(&"NOOP") {
            return Err(super::incompatible("NoopResetEnv", "action 0 must be NOOP"));
        }
        Ok(NoopReset { inner, noop_max })
    }
}

impl<E: Env> Env for NoopReset<E> {
    forward_to_inner!(obs_shape, observation, atari, atari_mut, episode, skip_drawing_next_step);

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.inner.reset(seed)?;
        let noops = self.inner.atari_mut().np_random().integers(1, self.noop_max as i64 + 1)?;
        for k in 0..noops {
            // Only the screen after the last no-op is looked at.
            if k + 1 < noops {
                self.inner.skip_drawing_next_step();
            }
            if self.inner.step(0)?.done() {
                self.inner.reset(seed)?;
            }
        }
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        self.inner.step(action)
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "NoopReset");
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "NoopReset")?;
        self.inner.load_state(input)
    }
}
