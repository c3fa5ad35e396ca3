//! Gymnasium's `ResizeObservation`.

use crate::image::AreaResize;
use crate::state;
use crate::{AtariEnv, Env, EnvError, Episode, Step};

/// `cv2.resize(obs, (width, height), interpolation=cv2.INTER_AREA)` on each observation, for
/// images of shape `(h, w)` or `(h, w, channels)`.
pub struct ResizeObservation<E> {
    inner: E,
    shape: Vec<usize>,
    resize: AreaResize,
    out: Vec<u8>,
    fresh: bool,
}

impl<E: Env> ResizeObservation<E> {
    /// `shape` is `(height, width)`, in Gymnasium's (numpy's) order.
    pub fn new(inner: E, shape: (usize, usize)) -> Result<Self, EnvError> {
        let (h, w, channels) = match *inner.obs_shape() {
            [h, w] => (h, w, 1),
            [h, w, c] => (h, w, c),
            ref other => {
                return Err(super::incompatible(
                    "ResizeObservation",
                    format!("needs a 2D or 3D image, got shape {other:?}"),
                ))
            }
        };
        let resize = AreaResize::new((h, w), shape, channels)?;
        let mut out_shape = vec![shape.0, shape.1];
        out_shape.extend_from_slice(&inner.obs_shape()[2..]);
        Ok(ResizeObservation {
            inner,
            out: vec![0; resize.dst_len()],
            shape: out_shape,
            resize,
            fresh: false,
        })
    }
}

impl<E: Env> Env for ResizeObservation<E> {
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
            self.resize.run(self.inner.observation(), &mut self.out);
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
        state::save_tag(out, "ResizeObservation");
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "ResizeObservation")?;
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
