//! Shared by the trainer's integration tests on Catch (trainer.rs, rainbow.rs).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use dqn::{Catch, Config, DqnError, Finish, ProgressBar, Trainer, TrainingEnv};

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

/// Trains `config` on Catch and returns the greedy score of its saved model over 100 games
/// (a noisy network plays with its mean weights, as `eval` does).
pub fn learned_score(what: &str, config: Config) -> f64 {
    let started = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let mut t = Trainer::new(config, Catch::new(1), dir.path()).unwrap();
    let summary = t.run(&never(), &mut quiet()).unwrap();
    assert_eq!(summary.finish, Finish::Completed);
    let mut net = qnet::QNet::from_file(
        &dqn::network_spec(t.config(), t.env().layout()).unwrap(),
        dqn::CATCH_ACTIONS,
        &dir.path().join("model.safetensors"),
    )
    .unwrap();
    let score = dqn::eval::mean_score(&mut net, &mut Catch::new(4), 100, 12345, 0.0).unwrap();
    eprintln!("catch with {what}: mean greedy score {score} after {:.1?}", started.elapsed());
    score
}
