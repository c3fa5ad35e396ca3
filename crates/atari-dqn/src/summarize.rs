//! `atari-dqn summarize`: per-game scores over seeds and the aggregates of Agarwal et al.
//! (2021) for run directories or sweep roots (see the `stats` crate).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use stats::bootstrap::Bootstrap;
use stats::{Summary, SummaryOptions};

use crate::output::emit;

#[derive(Args)]
pub struct SummarizeArgs {
    /// Run directories or sweep roots (searched for run directories).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Where summary.md, summary.csv, summary.json and the PNGs go [default: DIR/summary for one
    /// DIR, ./summary for several].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Training games averaged at the end of each run (at least 1).
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = crate::numbers::within(1, u64::MAX), allow_negative_numbers = true)]
    last: u64,
    /// Bootstrap replicates for the aggregates' intervals (rliable's 50,000; 1 to 1,000,000).
    #[arg(long, value_name = "N", default_value_t = Bootstrap::AGGREGATE_REPS as u64, value_parser = crate::numbers::within(1, Bootstrap::MAX_REPS as u64), allow_negative_numbers = true)]
    reps: u64,
    /// Seeds the bootstrap: the same seed gives the same intervals.
    #[arg(long, default_value_t = 0, value_parser = crate::numbers::any_u64, allow_negative_numbers = true)]
    seed: u64,
    /// Also print `{"games": .., "runs": .., "median": .., "mean": .., "iqm": .., "iqm_ci":
    /// [lo, hi]}` over the human-normalised final evaluations, as the last line.
    #[arg(long)]
    json: bool,
}

pub fn run(args: SummarizeArgs) -> Result<()> {
    let options = SummaryOptions {
        last_games: args.last as usize,
        bootstrap: Bootstrap { reps: args.reps as usize, ..Bootstrap::new(args.seed) },
        ..SummaryOptions::default()
    };
    let summary = Summary::read(&args.dirs, options)?;
    let out = match (&args.out, args.dirs.as_slice()) {
        (Some(out), _) => out.clone(),
        (None, [one]) => one.join("summary"),
        (None, _) => PathBuf::from("summary"),
    };
    let written = summary
        .write(&out, 1000, 600)
        .with_context(|| format!("cannot write the summary into {}", out.display()))?;
    let mut text = summary.markdown();
    text.push('\n');
    for f in &written {
        text.push_str(&format!("wrote {}\n", f.display()));
    }
    if args.json {
        text.push_str(&summary.json_line());
        text.push('\n');
    }
    emit(&text)
}
