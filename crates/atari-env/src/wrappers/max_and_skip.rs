//! SB3's `MaxAndSkipEnv`.

use crate::image::max_in_place;
use crate::state;
use crate::{Env, EnvError, Step};
use atari2600::state::Persist;

/// Repeats an action `skip` times, sums the rewards and returns the element-wise maximum of
/// the observations of the last two repeats (Atari sprites flicker between frames).
///
/// As in SB3, the two frame buffers start zeroed and persist: when the episode ends before
/// the last repeats, the maximum includes frames of an earlier step. A reset passes the inner
/// observation through unchanged. It always reads the last two repeats (its buffers outlive
/// the step), so it drops drawing hints from above and gives its own for the other repeats.
pub struct MaxAndSkip<E> {
    inner: E,
    skip: u32,
    frames: [Vec<u8>; 2],
    max: Vec<u8>,
    /// What `observation` returns: the maximum (after a step) or the inner one (after reset).
    showing_max: bool,
    max_fresh: bool,
}

impl<E: Env> MaxAndSkip<E> {
    pub fn new(inner: E, skip: u32) -> Result<Self, EnvError> {
        if skip == 0 {
            return Err(super::incompatible("MaxAndSkipEnv", "skip must be at least 1"));
        }
        let len = inner.obs_len();
        Ok(MaxAndSkip {
            inner,
            skip,
            frames: [vec![0; len], vec![0; len]],
            max: vec![0; len],
            showing_max: false,
            max_fresh: false,
        })
    }
}

impl<E: Env> Env for MaxAndSkip<E> {
    forward_to_inner!(obs_shape, atari, atari_mut, episode);

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.showing_max = false;
        self.inner.reset(seed)
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let mut total = Step { reward: 0.0, terminated: false, truncated: false };
        for i in 0..self.skip {
            if i + 2 < self.skip {
                self.inner.skip_drawing_next_step();
            }
            let step = self.inner.step(action)?;
            if i + 2 == self.skip {
                self.frames[0].copy_from_slice(self.inner.observation());
            }
            if i + 1 == self.skip {
                self.frames[1].copy_from_slice(self.inner.observation());
            }
            total.reward += step.reward;
            total.terminated = step.terminated;
            total.truncated = step.truncated;
            if step.done() {
                break;
            }
        }
        self.showing_max = true;
        self.max_fresh = false;
        Ok(total)
    }

    fn observation(&mut self) -> &[u8] {
        if !self.showing_max {
            return self.inner.observation();
        }
        if !self.max_fresh {
            self.max.copy_from_slice(&self.frames[0]);
            max_in_place(&mut self.max, &self.frames[1]);
            self.max_fresh = true;
        }
        &self.max
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "MaxAndSkip");
        state::save_bytes(out, &self.frames[0]);
        state::save_bytes(out, &self.frames[1]);
        self.showing_max.save(out);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "MaxAndSkip")?;
        state::load_bytes(input, &mut self.frames[0])?;
        state::load_bytes(input, &mut self.frames[1])?;
        self.showing_max.load(input)?;
        self.max_fresh = false;
        self.inner.load_state(input)
    }
}
