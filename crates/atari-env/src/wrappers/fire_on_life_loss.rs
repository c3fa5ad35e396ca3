//! FIRE after each lost life, for evaluation over whole games.

use crate::state;
use crate::{Env, EnvError, Step};
use atari2600::state::Persist;

/// Presses FIRE once after every step that loses a life without ending the game, and, when
/// asked, once after each reset.
///
/// Games such as Breakout wait for FIRE to serve the ball, at the start and after each lost
/// life. In training, SB3's `EpisodicLifeEnv` + `FireResetEnv` press it at every life's
/// start, and the report's loop presses it before each game; an evaluation plays whole games
/// without life-loss resets, so a greedy agent that never chose FIRE itself would stand still
/// until the frame limit. The press is part of the step that lost the life: its reward is
/// added and its observation is the one the step returns, so the agent acts on what follows
/// the serve.
pub struct FireOnLifeLoss<E> {
    inner: E,
    fire: usize,
    on_reset: bool,
    lives: i32,
}

impl<E: Env> FireOnLifeLoss<E> {
    /// Fails when the game has no FIRE action (nothing waits for it then).
    pub fn new(inner: E, on_reset: bool) -> Result<Self, EnvError> {
        let meanings = inner.atari().action_meanings();
        let Some(fire) = meanings.iter().position(|m| *m == "FIRE") else {
            return Err(super::incompatible(
                "FireOnLifeLoss",
                format!("the game has no FIRE action; the actions are {}", meanings.join(", ")),
            ));
        };
        Ok(FireOnLifeLoss { inner, fire, on_reset, lives: 0 })
    }
}

impl<E: Env> Env for FireOnLifeLoss<E> {
    forward_to_inner!(obs_shape, observation, atari, atari_mut, episode);

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.inner.reset(seed)?;
        // A game cannot end on its first press; should one, the next game starts unpressed
        // (seeded or not, as FireStarts and NoopReset continue).
        if self.on_reset && self.inner.step(self.fire)?.done() {
            self.inner.reset(None)?;
        }
        self.lives = self.inner.atari().ale().lives();
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let mut step = self.inner.step(action)?;
        if !step.done() && self.inner.atari().ale().lives() < self.lives {
            let fire = self.inner.step(self.fire)?;
            step.reward += fire.reward;
            step.terminated = fire.terminated;
            step.truncated = fire.truncated;
        }
        self.lives = self.inner.atari().ale().lives();
        Ok(step)
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "FireOnLifeLoss");
        self.lives.save(out);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "FireOnLifeLoss")?;
        self.lives.load(input)?;
        self.inner.load_state(input)
    }

    fn skip_drawing_next_step(&mut self) {
        // A press after the hinted step is drawn as usual, and its observation is the step's.
        self.inner.skip_drawing_next_step()
    }
}
