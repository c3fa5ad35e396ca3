//! `atari-dqn plot`: the report's training figures as PNG, for one run or several overlaid.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use dqn::figures::{write_figures, FigureOptions, RunLog};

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
    /// Steps per block that scores, losses and Q values are averaged over.
    #[arg(long, value_name = "STEPS", default_value_t = 10_000)]
    every: u64,
    /// Image size in pixels.
    #[arg(long, value_name = "W", default_value_t = 1000)]
    width: u32,
    #[arg(long, value_name = "H", default_value_t = 600)]
    height: u32,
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
