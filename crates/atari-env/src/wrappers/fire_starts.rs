//! The report's FIRE presses before each game.

use crate::{Env, EnvError, Step};

/// Presses FIRE (action 1) a random 1 to `max` times after each reset, as the report's loop
/// does with `for _ in range(random.randint(1, 30)): env.step(1)` before a game, steps it does
/// not store. As a wrapper those presses belong to the reset. The count is drawn from the base
/// env's own generator (`np_random`), so that it follows the env's seeding; the report draws it
/// from Python's global `random`, which no seed of the environment reaches.
///
/// The presses are frames of the game like any other: ALE counts them into the episode, so
/// the frame limit (`max_num_frames_per_episode`) can end the game during them. Then the
/// presses stop, the game stays ended (its [`Env::episode`] is recorded, truncated), and the
/// next [`Env::step`] reports the truncation without playing, so that a caller resets as after
/// any truncated step; without that, a count beyond the limit would start game after game
/// inside one reset and never return.
pub struct FireStarts<E> {
    inner: E,
    max: u32,
}

/// Whether [`FireStarts`] applies to a game with these actions: action 1 must be FIRE, as
/// SB3's `FireResetEnv` requires (the report's loop, written for Breakout, presses action 1
/// whatever it is). Games without FIRE (Ms. Pac-Man, Freeway, ...) start without the presses.
pub fn fire_starts_apply(action_meanings: &[&str]) -> bool {
    action_meanings.get(1) == Some(&"FIRE")
}

impl<E: Env> FireStarts<E> {
    /// Fails unless action 1 is FIRE ([`fire_starts_apply`]) and `max` is positive.
    pub fn new(inner: E, max: u32) -> Result<FireStarts<E>, EnvError> {
        let meanings = inner.atari().action_meanings();
        if !fire_starts_apply(&meanings) || max == 0 {
            return Err(super::incompatible(
                "FireStarts",
                format!(
                    "needs FIRE as action 1 and a positive count; the actions are {}, the count \
                     {max}",
                    meanings.join(", ")
                ),
            ));
        }
        Ok(FireStarts { inner, max })
    }
}

impl<E: Env> Env for FireStarts<E> {
    forward_to_inner!(obs_shape, observation, atari, atari_mut, episode, skip_drawing_next_step);

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.inner.reset(seed)?;
        let presses = self.inner.atari_mut().np_random().integers(1, i64::from(self.max) + 1)?;
        for _ in 0..presses {
            let step = self.inner.step(1)?;
            if step.truncated {
                break;
            }
            // A game cannot end while being served; should one, start another.
            if step.terminated {
                self.inner.reset(None)?;
            }
        }
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        // Only a reset whose presses reached the frame limit leaves a truncated game to step:
        // after any other truncated step the caller resets first.
        if self.inner.atari().ale().is_truncated() {
            return Ok(Step { reward: 0.0, terminated: false, truncated: true });
        }
        self.inner.step(action)
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        // Nothing of its own changes: the presses are drawn from the base env's generator.
        self.inner.save_state(out)
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        self.inner.load_state(input)
    }
}
