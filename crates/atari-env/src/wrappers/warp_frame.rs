//! SB3's `WarpFrame`.

use crate::image::{gray_opencv, rgb_to_gray, AreaResize};
use crate::state;
use crate::{AtariEnv, Env, EnvError, Episode, Step};

/// `cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)` then `cv2.resize(..., INTER_AREA)` to
/// `height x width x 1`: SB3's grayscale is OpenCV's, not ALE's luminance, and it is taken
/// before the resize.
pub struct WarpFrame<E> {
    inner: E,
    shape: Vec<usize>,
    resize: AreaResize,
    gray: Vec<u8>,
    out: Vec<u8>,
    fresh: bool,
}

impl<E: Env> WarpFrame<E> {
    pub fn new(inner: E, width: usize, height: usize) -> Result<Self, EnvError> {
        let &[h, w, 3] = inner.obs_shape() else {
            let shape = inner.obs_shape().to_vec();
            return Err(super::incompatible(
                "WarpFrame",
                format!("needs RGB observations (height, width, 3), got shape {shape:?}"),
            ));
        };
        let resize = AreaResize::new((h, w), (height, width), 1)?;
        Ok(WarpFrame {
            inner,
            shape: vec![height, width, 1],
            resize,
            gray: vec![0; h * w],
            out: vec![0; height * width],
            fresh: false,
        })
    }
}

impl<E: Env> Env for WarpFrame<E> {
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
            rgb_to_gray(self.inner.observation(), &mut self.gray, gray_opencv);
            self.resize.run(&self.gray, &mut self.out);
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
        state::save_tag(out, "WarpFrame");
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "WarpFrame")?;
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
