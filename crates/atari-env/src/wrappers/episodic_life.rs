//! SB3's `EpisodicLifeEnv`.

use crate::state;
use crate::{Env, EnvError, Step};
use atari2600::state::Persist;

/// Ends the (training) episode when a life is lost, but resets the game only when it is
/// really over: the reset after a life loss is a single no-op step. DeepMind's DQN did this
/// to make the cost of losing a life visible to the value estimate.
pub struct EpisodicLife<E> {
    inner: E,
    lives: i32,
    was_real_done: bool,
}

impl<E: Env> EpisodicLife<E> {
    pub fn new(inner: E) -> Self {
        EpisodicLife { inner, lives: 0, was_real_done: true }
    }
}

impl<E: Env> Env for EpisodicLife<E> {
    forward_to_inner!(obs_shape, observation, atari, atari_mut, episode, skip_drawing_next_step);

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        // After a life loss, a no-op step continues the game (unless that ends it).
        if self.was_real_done || self.inner.step(0)?.done() {
            self.inner.reset(seed)?;
        }
        self.lives = self.inner.atari().ale().lives();
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let mut step = self.inner.step(action)?;
        self.was_real_done = step.done();
        let lives = self.inner.atari().ale().lives();
        if 0 < lives && lives < self.lives {
            step.terminated = true;
        }
        self.lives = lives;
        Ok(step)
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "EpisodicLife");
        self.lives.save(out);
        self.was_real_done.save(out);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "EpisodicLife")?;
        self.lives.load(input)?;
        self.was_real_done.load(input)?;
        self.inner.load_state(input)
    }
}
