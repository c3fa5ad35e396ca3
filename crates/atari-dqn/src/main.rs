//! `atari-dqn`: train Deep Q-Network agents on Atari 2600 games, from pixels.
//!
//! This binary only parses the command line and hands each subcommand to the crate that does
//! the work; see the workspace README for the tour.

mod bench;
mod emulate;
mod eval;
mod game;
mod observe;
mod output;
mod plot;
mod reference;
mod roms;
mod train;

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
    Train(train::TrainArgs),
    /// Play whole games with a trained agent and print its score table (mean, std, min, max).
    Eval(eval::EvalArgs),
    /// Draw the report's training figures (PNG) from one run directory or several.
    Plot(plot::PlotArgs),
    /// Measure throughput (emulator, ...) beside the Python references when installed.
    Bench(bench::BenchArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Roms(args) => roms::run(args),
        Command::Emulate(args) => emulate::run(args),
        Command::Observe(args) => observe::run(args),
        Command::Train(args) => train::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Bench(args) => bench::run(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
