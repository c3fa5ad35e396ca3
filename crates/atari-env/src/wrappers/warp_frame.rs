//! SB3's `WarpFrame`.

use super::observation::{ObservationWrapper, Transform};
use crate::image::{gray_opencv, rgb_to_gray, AreaResize};
use crate::{Env, EnvError};

/// `cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)` then `cv2.resize(..., INTER_AREA)` to
/// `height x width x 1`: SB3's grayscale is OpenCV's, not ALE's luminance, and it is taken
/// before the resize.
pub type WarpFrame<E> = ObservationWrapper<E, Warp>;

/// [`WarpFrame`]'s transform, with the grayscale frame it resizes.
pub struct Warp {
    resize: AreaResize,
    gray: Vec<u8>,
}

impl Transform for Warp {
    const NAME: &'static str = "WarpFrame";

    fn apply(&mut self, input: &[u8], out: &mut [u8]) {
        rgb_to_gray(input, &mut self.gray, gray_opencv);
        self.resize.run(&self.gray, out);
    }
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
        let warp = Warp { resize, gray: vec![0; h * w] };
        Ok(ObservationWrapper::with(inner, vec![height, width, 1], warp))
    }
}
