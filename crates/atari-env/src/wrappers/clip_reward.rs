//! SB3's `ClipRewardEnv`.

use crate::state;
use crate::{AtariEnv, Env, EnvError, Episode, Step};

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
    fn obs_shape(&self) -> &[usize] {
        self.inner.obs_shape()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.inner.reset(seed)
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let step = self.inner.step(action)?;
        Ok(Step { reward: sign(step.reward), ..step })
    }

    fn observation(&mut self) -> &[u8] {
        self.inner.observation()
    }

    fn atari(&self) -> &AtariEnv {
        self.inner.atari()
    }

    fn atari_mut(&mut self) -> &mut AtariEnv {
        self.inner.atari_mut()
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "ClipReward");
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "ClipReward")?;
        self.inner.load_state(input)
    }

    fn episode(&self) -> Option<Episode> {
        self.inner.episode()
    }
    fn skip_drawing_next_step(&mut self) {
        self.inner.skip_drawing_next_step()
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
