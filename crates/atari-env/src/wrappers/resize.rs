//! Gymnasium's `ResizeObservation`.

use super::observation::{ObservationWrapper, Transform};
use crate::image::AreaResize;
use crate::{Env, EnvError};

/// `cv2.resize(obs, (width, height), interpolation=cv2.INTER_AREA)` on each observation, for
/// images of shape `(h, w)` or `(h, w, channels)`.
pub type ResizeObservation<E> = ObservationWrapper<E, AreaResize>;

impl Transform for AreaResize {
    const NAME: &'static str = "ResizeObservation";

    fn apply(&mut self, input: &[u8], out: &mut [u8]) {
        self.run(input, out);
    }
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
        Ok(ObservationWrapper::with(inner, out_shape, resize))
    }
}
