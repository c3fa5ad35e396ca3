//! `atari-dqn plot`: the report's training figures as PNG, for one run or several overlaid.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use dqn::figures::{write_figures, FigureOptions, RunLog, MAX_SIZE, MIN_SIZE};

use crate::output::emit;

#[derive(Args)]
pub struct PlotArgs {
    /// Run directories written by `atari-dqn train`; several (seeds of one configuration) are
    /// overlaid with their mean and spread.
    #[arg(required = true, value_name = "RUN_DIR")]
    runs: Vec<PathBuf>,
    /// Where the PNGs go [default: RUN_DIR/plots for one run, ./plots for several].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Steps per block that scores, losses and Q values are averaged over (at least 1).
    #[arg(
        long,
        value_name = "STEPS",
        default_value_t = 10_000,
        value_parser = clap::value_parser!(u64).range(1..),
        allow_negative_numbers = true
    )]
    every: u64,
    /// Image width in pixels (16 to 8192).
    #[arg(long, value_name = "W", default_value_t = 1000, value_parser = size(), allow_negative_numbers = true)]
    width: u32,
    /// Image height in pixels (16 to 8192).
    #[arg(long, value_name = "H", default_value_t = 600, value_parser = size(), allow_negative_numbers = true)]
    height: u32,
}

/// Chart sides as the plot crate draws them: a size outside would be clamped silently.
fn size() -> clap::builder::RangedI64ValueParser<u32> {
    clap::value_parser!(u32).range(i64::from(MIN_SIZE)..=i64::from(MAX_SIZE))
}

pub fn run(args: PlotArgs) -> Result<()> {
    let runs = args.runs.iter().map(|dir| RunLog::read(dir)).collect::<Result<Vec<_>, _>>()?;
    let out = match (&args.out, args.runs.as_slice()) {
        (Some(out), _) => out.clone(),
        (None, [one]) => one.join("plots"),
        (None, _) => PathBuf::from("plots"),
    };
    let options =
        FigureOptions { block: args.every as f64, width: args.width, height: args.height };
    let written = write_figures(&runs, &out, options)
        .with_context(|| format!("cannot draw the figures into {}", out.display()))?;
    let mut text = String::new();
    for f in &written.files {
        text.push_str(&format!("wrote {}\n", f.display()));
    }
    for s in &written.skipped {
        text.push_str(&format!("skipped {s}\n"));
    }
    emit(&text)
}
