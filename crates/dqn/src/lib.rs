//! The DQN agent and trainer: replay memory, the learning loop, presets, checkpoints, resume
//! and logs.
//!
//! - [`Config`]: every setting, with the report's names; presets in `configs/` ([`PRESETS`]).
//! - [`ReplayMemory`]: each frame stored once, stacks rebuilt exactly as the environment
//!   produced them.
//! - [`Trainer`]: the loop of Mnih et al. (2015) as CleanRL's `dqn_atari.py` writes it, over
//!   any [`TrainingEnv`]: the Atari vector env ([`AtariVector`]) or the small [`Catch`] game;
//!   with its run directory (config, `metrics.csv`, TensorBoard events, checkpoints, best
//!   model) and exact resume.
//! - [`tensorboard`]: event files written and read without a protobuf library.
//! - [`eval`]: whole-game evaluation of a trained agent (the report's Table 7.2), with
//!   videos of every frame and a live window.
//! - [`figures`]: the report's training curves from run directories, one run or several.
//! - [`saliency`]: perturbation saliency maps (Greydanus et al. 2018) of a playing agent,
//!   overlaid on the game's frames.
//! - [`videos`]: videos while training (`capture_video`), one evaluation game of the current
//!   network every `video_every` steps, without changing the run.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! use dqn::{Catch, Config, ProgressBar, Trainer};
//!
//! let mut config = Config::preset("report-run1")?;
//! config.apply_overrides(&["env_preset=catch", "network=tiny", "fire_starts=0", "total_steps=20000"])?;
//! let mut trainer = Trainer::new(config, Catch::new(1), "runs/catch".as_ref())?;
//! let summary = trainer.run(&AtomicBool::new(false), &mut ProgressBar::new())?;
//! println!("{} games, best mean score {:?}", summary.games, summary.best_score);
//! # Ok::<(), dqn::DqnError>(())
//! ```

mod catch;
pub mod checkpoint;
pub mod config;
mod env;
mod error;
pub mod eval;
pub mod figures;
mod files;
pub mod metrics;
mod progress;
pub mod replay;
pub mod saliency;
pub mod tensorboard;
mod trainer;
pub mod videos;

pub use catch::{Catch, CatchBatch, CATCH_ACTIONS};
pub use config::network_spec;
pub use config::{
    Config, EnvPreset, LossKind, NetworkKind, OptimizerKind, DEFAULT_PRESET, PRESETS,
};
pub use env::{fire_starts_left_out, AtariVector, GameEnd, Outcome, TrainingEnv};
pub use error::DqnError;
pub use progress::{ProgressBar, Status};
pub use replay::{
    Compression, ObsLayout, PriorityOptions, ReplayMemory, ReplayOptions, SampleBuffers,
};
pub use rng::{stream, Rng};
pub use trainer::{claim_run_dir, Finish, StepTimes, Summary, Trainer};
