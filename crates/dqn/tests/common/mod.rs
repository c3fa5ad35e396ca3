//! Shared by the trainer's integration tests on Catch (trainer.rs, rainbow.rs).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use dqn::{Catch, Config, DqnError, ProgressBar};

/// A progress bar that prints nothing.
pub fn quiet() -> ProgressBar {
    ProgressBar::with(false)
}

/// A stop flag nobody raises.
pub fn never() -> AtomicBool {
    AtomicBool::new(false)
}

/// The environment factory a resume takes: Catch with the config's number of environments.
pub fn catch_env(c: &Config) -> Result<Catch, DqnError> {
    Ok(Catch::new(c.num_envs))
}

/// A file's bytes, or a panic naming the file.
pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The run's latest checkpoint directory.
pub fn latest(dir: &Path) -> PathBuf {
    let name = std::fs::read_to_string(dir.join("checkpoints/latest")).unwrap();
    dir.join("checkpoints").join(name.trim())
}
