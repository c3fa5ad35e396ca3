//! Gymnasium's `RecordEpisodeStatistics`.

use crate::state;
use crate::{Env, EnvError, Episode, Step};
use atari2600::state::Persist;

/// Sums the rewards and counts the steps of each episode of its inner environment, and
/// reports the totals at the step that ends it. Placed right above the base env (as CleanRL
/// places it), it measures whole games with raw rewards, whatever the wrappers above do.
pub struct RecordEpisodeStatistics<E> {
    inner: E,
    total_reward: f64,
    length: u64,
    finished: Option<Episode>,
}

impl<E: Env> RecordEpisodeStatistics<E> {
    pub fn new(inner: E) -> Self {
        RecordEpisodeStatistics { inner, total_reward: 0.0, length: 0, finished: None }
    }
}

impl<E: Env> Env for RecordEpisodeStatistics<E> {
    forward_to_inner!(obs_shape, observation, atari, atari_mut, skip_drawing_next_step);

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.inner.reset(seed)?;
        self.total_reward = 0.0;
        self.length = 0;
        self.finished = None;
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let step = self.inner.step(action)?;
        self.total_reward += step.reward;
        self.length += 1;
        self.finished = step.done().then(|| Episode {
            total_reward: self.total_reward,
            length: self.length,
            frames: self.inner.atari().ale().episode_frame_number(),
        });
        Ok(step)
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "RecordEpisodeStatistics");
        self.total_reward.save(out);
        self.length.save(out);
        self.finished.save(out);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "RecordEpisodeStatistics")?;
        self.total_reward.load(input)?;
        self.length.load(input)?;
        self.finished.load(input)?;
        self.inner.load_state(input)
    }

    fn episode(&self) -> Option<Episode> {
        self.finished
    }
}
