//! `atari-dqn`: train Deep Q-Network agents on Atari 2600 games, from pixels.
//!
//! This binary only parses the command line and hands each subcommand to the crate that does
//! the work; see the workspace README for the tour.

/// `eprintln!` that cannot panic: after SIGHUP the terminal may be gone, and a run must still
/// write its checkpoint and exit cleanly rather than die on a failed message.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod bench;
mod emulate;
mod eval;
mod export;
mod game;
mod numbers;
mod observe;
mod output;
mod plot;
mod reference;
mod roms;
mod saliency;
mod signals;
mod summarize;
mod sweep;
mod train;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "atari-dqn", version, about = "Deep Q-Networks on Atari 2600 games, in pure Rust")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Install and list the Atari ROMs (ALE's set, fetched from the ale-py wheel on PyPI).
    Roms(roms::RomsArgs),
    /// Play ALE action ids one frame each and write ALE's per-frame trace (RAM, screen, reward).
    Emulate(emulate::EmulateArgs),
    /// Play minimal-action-set indices through Gymnasium's AtariPreprocessing; write observation MD5s.
    Observe(observe::ObserveArgs),
    /// Train a DQN agent (presets from configs/; --resume continues a run).
    #[command(after_long_help = dqn::config::keys_help())]
    Train(train::TrainArgs),
    /// Play whole games with a trained agent and print its score table (mean, std, min, max).
    Eval(eval::EvalArgs),
    /// Write a trained run as a Hugging Face model folder (card, weights, config, score, replay).
    Export(export::ExportArgs),
    /// Perturbation saliency maps (Greydanus et al. 2018) of an agent's play, as PNG overlays.
    Saliency(saliency::SaliencyArgs),
    /// Draw the report's training figures (PNG) from one run directory or several.
    Plot(plot::PlotArgs),
    /// Scores over seeds and games: per-game tables, human-normalised IQM, median, mean and
    /// optimality gap with bootstrap CIs, performance profiles (Markdown, CSV, JSON, PNG).
    Summarize(summarize::SummarizeArgs),
    /// Run a spec's games x seeds x presets x key grid, locally N at a time or as a Slurm job
    /// array; each run is trained, then evaluated (rerun to resume; --status to see where).
    Sweep(sweep::SweepArgs),
    /// Measure throughput (emulator, ...) beside the Python references when installed.
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let done = |r: anyhow::Result<()>| r.map(|()| ExitCode::SUCCESS);
    let result = match cli.command {
        Command::Roms(args) => done(roms::run(args)),
        Command::Emulate(args) => done(emulate::run(args)),
        Command::Observe(args) => done(observe::run(args)),
        Command::Train(args) => train::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Export(args) => export::run(args),
        Command::Saliency(args) => saliency::run(args),
        Command::Plot(args) => done(plot::run(args)),
        Command::Summarize(args) => done(summarize::run(args)),
        Command::Sweep(args) => sweep::run(args),
        Command::Bench(args) => done(bench::run(args)),
    };
    result.unwrap_or_else(|e| {
        say!("error: {}", error_message(&e));
        ExitCode::FAILURE
    })
}

/// The error and its causes, each cause once: many of our errors already quote their source
/// in their own message, which `{:#}` would print a second time.
fn error_message(e: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    message
}

#[cfg(test)]
mod tests {
    use super::error_message;

    #[test]
    fn causes_are_printed_once_each() {
        /// An error that quotes its source in its own message, as many of ours do.
        #[derive(Debug)]
        struct Quoting(std::io::Error);
        impl std::fmt::Display for Quoting {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "the state is invalid: {}", self.0)
            }
        }
        impl std::error::Error for Quoting {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let inner = std::io::Error::other("truncated");
        let e = anyhow::Error::new(Quoting(inner)).context("cannot resume runs/x");
        assert_eq!(error_message(&e), "cannot resume runs/x: the state is invalid: truncated");
        let plain = anyhow::anyhow!("disk full").context("cannot write metrics.csv");
        assert_eq!(error_message(&plain), "cannot write metrics.csv: disk full");
    }
}
