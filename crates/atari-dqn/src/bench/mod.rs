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

/// The longest measurement a `--seconds` may ask for: a day. Beyond it a value is a typo
/// (`1e30` would also overflow a `Duration`).
const MAX_SECONDS: f64 = 86_400.0;

/// The most steps a bench count may ask for: hours of work even for the fastest benchmark.
const MAX_STEPS: u64 = 10_000_000;

/// The most rounds a bench may repeat its measurements.
const MAX_ROUNDS: u64 = 100;

/// The value parser of every `--seconds`: a finite number of seconds above 0, at most a day.
/// (Those arguments also accept a leading minus, so that `-1` reaches this check instead of
/// being taken for a flag.)
pub(crate) fn seconds(s: &str) -> Result<f64, String> {
    let range = format!("a number of seconds above 0 and at most {MAX_SECONDS} (a day)");
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= MAX_SECONDS => Ok(v),
        _ => Err(format!("give {range}")),
    }
}

/// A whole number in `lo..=hi`, with the range in the message.
fn count(s: &str, lo: u64, hi: u64) -> Result<u64, String> {
    match s.trim().parse::<u64>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!("give a whole number from {lo} to {hi}")),
    }
}

/// The value parser of step counts (`--steps`, `--env-steps`, `--train-steps`).
pub(crate) fn steps(s: &str) -> Result<u64, String> {
    count(s, 1, MAX_STEPS)
}

/// The value parser of `--learning-starts`: at least one batch of 32 transitions stored
/// before the first update.
pub(crate) fn learning_starts(s: &str) -> Result<u64, String> {
    count(s, 32, MAX_STEPS)
}

/// The value parser of `--rounds`.
pub(crate) fn rounds(s: &str) -> Result<usize, String> {
    count(s, 1, MAX_ROUNDS).map(|v| v as usize)
}

/// The value parser of `--threads`: what the Q-network engine's thread pool takes.
pub(crate) fn threads(s: &str) -> Result<usize, String> {
    count(s, 1, qnet::MAX_THREADS as u64).map(|v| v as usize)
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

/// The median of a set of rates (the middle one, or the mean of the middle two): numpy's, as
/// `summarize` computes it.
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    stats::aggregate::median(&mut v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_and_counts_are_refused_outside_their_ranges() {
        assert_eq!(seconds("2.5"), Ok(2.5));
        assert_eq!(seconds("86400"), Ok(86_400.0));
        for bad in ["0", "-1", "nan", "inf", "1e30", "86401", "x", ""] {
            let e = seconds(bad).unwrap_err();
            assert!(e.contains("above 0 and at most 86400 (a day)"), "{bad}: {e}");
        }
        assert_eq!(steps("10000000"), Ok(10_000_000));
        assert_eq!(learning_starts("32"), Ok(32));
        assert_eq!(rounds("3"), Ok(3));
        assert_eq!(threads("1"), Ok(1));
        for (parse, bad) in [
            (steps as fn(&str) -> Result<u64, String>, "0"),
            (steps, "-5"),
            (steps, "10000001"),
            (steps, "18446744073709551615"),
            (learning_starts, "31"),
        ] {
            assert!(parse(bad).unwrap_err().starts_with("give a whole number from "), "{bad}");
        }
        assert!(rounds("0").unwrap_err().contains("from 1 to 100"));
        assert!(threads("0").is_err() && threads(&(qnet::MAX_THREADS + 1).to_string()).is_err());
    }
}
