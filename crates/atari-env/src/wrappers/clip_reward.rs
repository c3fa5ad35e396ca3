//! SB3's `ClipRewardEnv`.

use crate::state;
use crate::{Env, EnvError, Step};

/// Replaces each reward by its sign (`np.sign`), so one learning rate fits every game.
pub struct ClipReward<E> {
    inner: E,
}

impl<E: Env> ClipReward<E> {
    pub fn new(inner: E) -> Self {
        ClipReward { inner }
    }
}

/// `np.sign`: -1, 0 or 1 (and 0 stays 0, unlike `f64::signum`).
fn sign(r: f64) -> f64 {
    if r > 0.0 {
        1.0
    } else if r < 0.0 {
        -1.0
    } else {
        r
    }
}

impl<E: Env> Env for ClipReward<E> {
    forward_to_inner!(
        obs_shape,
        reset,
        observation,
        atari,
        atari_mut,
        episode,
        skip_drawing_next_step
    );

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let step = self.inner.step(action)?;
        Ok(Step { reward: sign(step.reward), ..step })
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "ClipReward");
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "ClipReward")?;
        self.inner.load_state(input)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn sign_keeps_zero() {
        assert_eq!(super::sign(0.0), 0.0);
        assert_eq!(super::sign(7.0), 1.0);
        assert_eq!(super::sign(-200.0), -1.0);
    }
}
