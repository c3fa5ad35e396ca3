//! What Gymnasium's `ObservationWrapper` is: a wrapper that changes only the observation.

use crate::state;
use crate::{Env, EnvError, Step};

/// How an [`ObservationWrapper`] turns its inner environment's observation into its own.
/// (`Send`, as environments are: a vector env steps them on worker threads.)
pub trait Transform: Send {
    /// The Python class reproduced, which also tags the wrapper's saved state.
    const NAME: &'static str;
    /// Writes the transformed `input` into `out` (of the wrapper's observation length).
    fn apply(&mut self, input: &[u8], out: &mut [u8]);
}

/// An environment whose observations are `T`'s transform of `E`'s, everything else passed
/// through. The transform runs once per reset or step, when the observation is first read,
/// so that steps whose observation nobody looks at (inside a frame skip) cost nothing.
pub struct ObservationWrapper<E, T> {
    inner: E,
    shape: Vec<usize>,
    transform: T,
    out: Vec<u8>,
    fresh: bool,
}

impl<E: Env, T: Transform> ObservationWrapper<E, T> {
    /// `transform` makes observations of `shape` from `inner`'s.
    pub(super) fn with(inner: E, shape: Vec<usize>, transform: T) -> Self {
        let out = vec![0; shape.iter().product()];
        ObservationWrapper { inner, shape, transform, out, fresh: false }
    }
}

impl<E: Env, T: Transform> Env for ObservationWrapper<E, T> {
    forward_to_inner!(atari, atari_mut, episode, skip_drawing_next_step);

    fn obs_shape(&self) -> &[usize] {
        &self.shape
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.fresh = false;
        self.inner.reset(seed)
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        self.fresh = false;
        self.inner.step(action)
    }

    fn observation(&mut self) -> &[u8] {
        if !self.fresh {
            self.transform.apply(self.inner.observation(), &mut self.out);
            self.fresh = true;
        }
        &self.out
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, T::NAME);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, T::NAME)?;
        self.fresh = false;
        self.inner.load_state(input)
    }
}
