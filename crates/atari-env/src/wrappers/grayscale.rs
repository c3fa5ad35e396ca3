//! Gymnasium's `GrayscaleObservation`.

use crate::image::{gray_gymnasium, rgb_to_gray};
use crate::state;
use crate::{AtariEnv, Env, EnvError, Episode, Step};

/// RGB `(h, w, 3)` to `(h, w)` with Gymnasium's weights (0.2125, 0.7154, 0.0721), truncated:
/// neither ALE's luminance nor OpenCV's.
pub struct GrayscaleObservation<E> {
    inner: E,
    shape: Vec<usize>,
    out: Vec<u8>,
    fresh: bool,
}

impl<E: Env> GrayscaleObservation<E> {
    pub fn new(inner: E) -> Result<Self, EnvError> {
        let &[h, w, 3] = inner.obs_shape() else {
            let shape = inner.obs_shape().to_vec();
            return Err(super::incompatible(
                "GrayscaleObservation",
                format!("needs an image with 3 channels, got shape {shape:?}"),
            ));
        };
        Ok(GrayscaleObservation { inner, shape: vec![h, w], out: vec![0; h * w], fresh: false })
    }
}

impl<E: Env> Env for GrayscaleObservation<E> {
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
            rgb_to_gray(self.inner.observation(), &mut self.out, gray_gymnasium);
            self.fresh = true;
        }
        &self.out
    }

    fn atari(&self) -> &AtariEnv {
        self.inner.atari()
    }

    fn atari_mut(&mut self) -> &mut AtariEnv {
        self.inner.atari_mut()
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "GrayscaleObservation");
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "GrayscaleObservation")?;
        self.fresh = false;
        self.inner.load_state(input)
    }

    fn episode(&self) -> Option<Episode> {
        self.inner.episode()
    }
    fn skip_drawing_next_step(&mut self) {
        self.inner.skip_drawing_next_step()
    }
}
