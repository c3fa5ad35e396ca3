//! Gymnasium's `GrayscaleObservation`.

use super::observation::{ObservationWrapper, Transform};
use crate::image::{gray_gymnasium, rgb_to_gray};
use crate::{Env, EnvError};

/// RGB `(h, w, 3)` to `(h, w)` with Gymnasium's weights (0.2125, 0.7154, 0.0721), truncated:
/// neither ALE's luminance nor OpenCV's.
pub type GrayscaleObservation<E> = ObservationWrapper<E, GymnasiumGray>;

/// [`GrayscaleObservation`]'s transform.
pub struct GymnasiumGray;

impl Transform for GymnasiumGray {
    const NAME: &'static str = "GrayscaleObservation";

    fn apply(&mut self, input: &[u8], out: &mut [u8]) {
        rgb_to_gray(input, out, gray_gymnasium);
    }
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
        Ok(ObservationWrapper::with(inner, vec![h, w], GymnasiumGray))
    }
}
