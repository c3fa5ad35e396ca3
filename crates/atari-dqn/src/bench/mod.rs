//! `atari-dqn bench ...`: throughput of each part, beside its reference when installed.

mod emulator;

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
}

pub fn run(args: BenchArgs) -> Result<()> {
    match args.what {
        BenchWhat::Emulator(a) => emulator::run(a),
    }
}
