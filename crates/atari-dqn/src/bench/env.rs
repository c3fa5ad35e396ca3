//! `atari-dqn bench env`: the preprocessing pipeline in a vector env against ale-py's
//! `AtariVectorEnv` doing the same work (see `atari_env::bench`).

use std::time::Duration;

use anyhow::{Context, Result};
use atari_env::{bench, RomImage};
use clap::Args;

use crate::output::emit;
use crate::reference;

const ENV_BENCH: &str = include_str!("../../../../tools/env_bench_ale.py");

const GAME: &str = "breakout";

#[derive(Args)]
pub struct EnvArgs {
    /// Seconds per measurement (above 0, at most a day).
    #[arg(long, default_value_t = 3.0, value_parser = super::seconds, allow_negative_numbers = true)]
    seconds: f64,
    /// Rounds (1 to 100); each measures ours and ale-py back to back in every configuration.
    #[arg(long, default_value_t = 3, value_parser = super::rounds, allow_negative_numbers = true)]
    rounds: usize,
    /// Skip ale-py even when it is installed.
    #[arg(long)]
    no_reference: bool,
    /// One JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: EnvArgs) -> Result<()> {
    let rom =
        atari_roms::RomDir::default_location().load_or_install(GAME, |m| say!("note: {m}"))?;
    let with_reference = !args.no_reference && reference::has_module("ale_py");
    if !with_reference && !args.no_reference {
        say!(
            "note: ale-py is not importable by {}; measuring ours only (set ATARI_DQN_PYTHON to a Python with ale-py==0.12.1, e.g. the .venv/bin/python that tools/make_venv.sh builds)",
            reference::python().to_string_lossy()
        );
    }
    let duration = Duration::from_secs_f64(args.seconds);
    let ale_py = |envs: usize, threads: usize, seed: u64| -> Result<Option<f64>> {
        if !with_reference {
            return Ok(None);
        }
        let flags = [
            ("--game", GAME.to_string()),
            ("--envs", envs.to_string()),
            ("--threads", threads.to_string()),
            ("--seconds", args.seconds.to_string()),
            ("--seed", seed.to_string()),
        ];
        let argv: Vec<String> = flags.into_iter().flat_map(|(k, v)| [k.to_string(), v]).collect();
        let line = reference::run_script("tools/env_bench_ale.py", ENV_BENCH, &argv)?;
        let rate = reference::json_number(&line, "steps_per_s")
            .with_context(|| format!("unexpected output from tools/env_bench_ale.py: {line}"))?;
        Ok(Some(rate))
    };
    let progress = |line: &str| say!("{line}");
    let rows = bench::run(&RomImage::from(&rom), duration, args.rounds, ale_py, progress)?;
    emit(&if args.json {
        bench::json(&rows, GAME, duration, args.rounds)
    } else {
        bench::table(&rows, GAME, duration, args.rounds)
    })
}
