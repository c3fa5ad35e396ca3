//! `atari-dqn bench ...`: throughput of each part, beside its reference when installed.

mod emulator;
mod env;
mod learner;
mod report;
mod train;

use anyhow::Result;
use clap::{Args, Subcommand};

#[derive(Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    what: BenchWhat,
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Emulated frames per second on one core under random actions, beside ALE (ale-py).
    Emulator(emulator::EmulatorArgs),
    /// Environment steps per second of the preprocessing pipeline in a vector env, beside ale-py's AtariVectorEnv.
    Env(env::EnvArgs),
    /// DQN updates/s and batch-1 actions/s of the Nature CNN, beside PyTorch.
    Learner(learner::LearnerArgs),
    /// Full DQN training steps per second on Breakout, beside CleanRL's dqn_atari.py loop.
    Train(train::TrainBenchArgs),
    /// The report's Table 7.1 (environment-only and full-DQN steps/s, run-time projections).
    Report(report::ReportArgs),
}

pub fn run(args: BenchArgs) -> Result<()> {
    match args.what {
        BenchWhat::Emulator(a) => emulator::run(a),
        BenchWhat::Env(a) => env::run(a),
        BenchWhat::Learner(a) => learner::run(a),
        BenchWhat::Train(a) => train::run(a),
        BenchWhat::Report(a) => report::run(a),
    }
}
