//! What the trainer needs from environments, and the Atari vector env behind it.
//!
//! The trainer is generic over [`TrainingEnv`] so that the learning test drives the very loop
//! that trains on Atari, with the small [`crate::Catch`] game instead of an emulator.

use atari_env::wrappers::{fire_starts_apply, FireStarts};
use atari_env::{AtariConfig, BatchView, EnvError, EnvPreset, Pipeline, RomImage, VectorEnv};

use crate::replay::ObsLayout;
use crate::DqnError;

/// A finished game with its raw (unclipped) score and length, as `RecordEpisodeStatistics`
/// reports them (see [`crate::metrics`] for what the length counts).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GameEnd {
    pub score: f64,
    pub length: u64,
}

/// The batch of the last reset or step, one entry per environment, with same-step autoreset:
/// an environment whose episode ended shows its next episode's first observation and keeps the
/// last one in [`Outcome::final_obs`].
pub trait Outcome {
    /// All observations, environment after environment.
    fn obs(&self) -> &[u8];
    fn final_obs(&self, env: usize) -> Option<&[u8]>;
    /// The reward of the step as the environment gives it (clipped or not by its wrappers).
    fn reward(&self, env: usize) -> f64;
    fn terminated(&self, env: usize) -> bool;
    fn truncated(&self, env: usize) -> bool;
    /// Lives left at the end of the step (before any autoreset).
    fn lives(&self, env: usize) -> i32;
    /// Lives in the state the observation shows: [`Outcome::lives`], except after an
    /// autoreset, where they are the next episode's at its start.
    fn obs_lives(&self, env: usize) -> i32;
    /// The game that ended at this step, if one did.
    fn game_end(&self, env: usize) -> Option<GameEnd>;
}

/// `num_envs` environments stepped together.
pub trait TrainingEnv {
    type Outcome<'a>: Outcome
    where
        Self: 'a;

    fn num_envs(&self) -> usize;
    fn num_actions(&self) -> usize;
    fn layout(&self) -> ObsLayout;
    /// Resets every environment, environment `i` with seed `seed + i`.
    fn reset(&mut self, seed: u64) -> Result<Self::Outcome<'_>, DqnError>;
    fn step(&mut self, actions: &[usize]) -> Result<Self::Outcome<'_>, DqnError>;
    /// Everything that determines the environments' future (emulators, random streams, wrapper
    /// buffers), for an exact resume; `None` when this environment cannot save it.
    fn save_state(&self) -> Option<Vec<u8>>;
    /// Restores [`TrainingEnv::save_state`]'s bytes.
    fn load_state(&mut self, state: &[u8]) -> Result<(), DqnError>;
    /// The Atari game these environments play, for the training videos (`capture_video`),
    /// which play it on an evaluation environment of their own; `None` (the default) for an
    /// environment without a screen to record, such as Catch.
    fn rom(&self) -> Option<&RomImage> {
        None
    }
}

impl Outcome for BatchView<'_> {
    fn obs(&self) -> &[u8] {
        BatchView::obs(self)
    }
    fn final_obs(&self, env: usize) -> Option<&[u8]> {
        BatchView::final_obs(self, env)
    }
    fn reward(&self, env: usize) -> f64 {
        self.rewards()[env]
    }
    fn terminated(&self, env: usize) -> bool {
        BatchView::terminated(self)[env]
    }
    fn truncated(&self, env: usize) -> bool {
        BatchView::truncated(self)[env]
    }
    fn lives(&self, env: usize) -> i32 {
        self.infos()[env].lives
    }
    fn obs_lives(&self, env: usize) -> i32 {
        self.obs_infos()[env].lives
    }
    fn game_end(&self, env: usize) -> Option<GameEnd> {
        self.episodes()[env].map(|e| GameEnd { score: e.total_reward, length: e.length })
    }
}

/// Atari games through an `atari-env` preset in a [`VectorEnv`].
pub struct AtariVector {
    env: VectorEnv,
    layout: ObsLayout,
    rom: RomImage,
    fire_starts_note: Option<String>,
}

/// What a run or an evaluation says once at its start when its `fire_starts` do not apply to
/// the game ([`fire_starts_apply`]: action 1 is not FIRE), so that its games start without
/// them; `None` when they apply or none are asked for.
pub fn fire_starts_left_out(fire_starts: u32, action_meanings: &[&str]) -> Option<String> {
    (fire_starts > 0 && !fire_starts_apply(action_meanings)).then(|| {
        format!(
            "the game's action 1 is not FIRE (its actions are {}), so its games start without \
             the report's FIRE presses (fire_starts = {fire_starts}), as SB3's FireResetEnv \
             leaves out its press",
            action_meanings.join(", ")
        )
    })
}

impl AtariVector {
    /// `num_envs` copies of `preset` on `rom`, stepped on `threads` threads (at most one per
    /// environment), with the report's FIRE presses after each new game when `fire_starts > 0`
    /// (report preset only) and the game's action 1 is FIRE ([`AtariVector::fire_starts_note`]
    /// says when it is not).
    pub fn new(
        rom: &RomImage,
        preset: EnvPreset,
        num_envs: usize,
        threads: usize,
        fire_starts: u32,
    ) -> Result<AtariVector, DqnError> {
        AtariVector::with_base(rom, preset, &preset.base_config(), num_envs, threads, fire_starts)
    }

    /// [`AtariVector::new`] with the composition on another base env (a Gymnasium id's
    /// settings, a game mode): [`crate::Config::base_env`].
    pub fn with_base(
        rom: &RomImage,
        preset: EnvPreset,
        base: &AtariConfig,
        num_envs: usize,
        threads: usize,
        fire_starts: u32,
    ) -> Result<AtariVector, DqnError> {
        let pipelines = (0..num_envs)
            .map(|_| match (preset, fire_starts) {
                (_, 0) => preset.build(rom, base),
                (p, n) if p.is_report() => with_fire_starts(rom, p, base, n),
                (p, _) => Err(EnvError::Incompatible {
                    wrapper: "fire_starts",
                    reason: format!(
                        "the report's FIRE presses are only for the report preset, not {p}"
                    ),
                }),
            })
            .collect::<Result<Vec<Pipeline>, EnvError>>()?;
        let shape = pipelines[0].obs_shape().to_vec();
        let fire_starts_note = fire_starts_left_out(fire_starts, &pipelines[0].action_meanings());
        // SB3's WarpFrame keeps a channel axis of 1: the bytes are those of [stack, h, w].
        let (stack, height, width) = match shape[..] {
            [stack, height, width] | [stack, height, width, 1] => (stack, height, width),
            _ => {
                return Err(DqnError::Config(format!(
                    "preset {preset} gives observations of shape {shape:?}, the trainer needs \
                     grayscale stacks [stack, height, width]"
                )))
            }
        };
        // The report's pipeline max-pools whole stacks, so its consecutive observations share
        // no frames; every other preset slides its stack by one frame per step.
        let planes_per_step = if preset.pools_whole_stacks() { stack } else { 1 };
        let env = VectorEnv::new(pipelines, threads.clamp(1, num_envs))?;
        let layout = ObsLayout { stack, height, width, planes_per_step };
        Ok(AtariVector { env, layout, rom: rom.clone(), fire_starts_note })
    }

    pub fn vector(&self) -> &VectorEnv {
        &self.env
    }

    /// [`fire_starts_left_out`] for this env's game: the note to give once when the run
    /// starts, if its FIRE presses were left out.
    pub fn fire_starts_note(&self) -> Option<&str> {
        self.fire_starts_note.as_deref()
    }
}

impl TrainingEnv for AtariVector {
    type Outcome<'a> = BatchView<'a>;

    fn num_envs(&self) -> usize {
        self.env.num_envs()
    }
    fn num_actions(&self) -> usize {
        self.env.num_actions()
    }
    fn layout(&self) -> ObsLayout {
        self.layout
    }
    fn reset(&mut self, seed: u64) -> Result<BatchView<'_>, DqnError> {
        Ok(self.env.reset(Some(seed))?)
    }
    fn step(&mut self, actions: &[usize]) -> Result<BatchView<'_>, DqnError> {
        Ok(self.env.step(actions)?)
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        // Only a vector env broken by an earlier failure cannot be saved; that failure has
        // already stopped the run.
        self.env.save_state().ok()
    }
    fn load_state(&mut self, state: &[u8]) -> Result<(), DqnError> {
        Ok(self.env.load_state(state)?)
    }
    fn rom(&self) -> Option<&RomImage> {
        Some(&self.rom)
    }
}

/// One of the report's compositions with [`FireStarts`] on top.
fn with_fire_starts(
    rom: &RomImage,
    preset: EnvPreset,
    base: &AtariConfig,
    max: u32,
) -> Result<Pipeline, EnvError> {
    let env = preset.env(rom, base)?;
    if !fire_starts_apply(&env.atari().action_meanings()) {
        return Ok(Pipeline::new(env));
    }
    Ok(Pipeline::new(Box::new(FireStarts::new(env, max)?)))
}
