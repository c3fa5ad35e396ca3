//! `atari-dqn bench emulator`: our emulator against ALE's, game by game.

use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;

use crate::output::emit;
use crate::reference;

const ALE_BENCH: &str = include_str!("../../../../tools/ale_bench.py");

/// The seven games of the DQN paper.
const GAMES: &[&str] =
    &["breakout", "pong", "space_invaders", "enduro", "qbert", "seaquest", "beam_rider"];

#[derive(Args)]
pub struct EmulatorArgs {
    /// Games to measure (ALE ids, comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = GAMES.iter().map(|s| s.to_string()).collect::<Vec<_>>())]
    games: Vec<String>,
    /// Seconds of emulation per game and per emulator.
    #[arg(long, default_value_t = 5.0)]
    seconds: f64,
    /// Skip ALE even when ale-py is installed.
    #[arg(long)]
    no_reference: bool,
    /// One JSON line per game instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: EmulatorArgs) -> Result<()> {
    let store = atari_roms::RomDir::default_location();
    let reference = !args.no_reference && reference::has_module("ale_py");
    if !reference && !args.no_reference && !args.json {
        eprintln!(
            "note: ale-py is not importable by {}; measuring ours only (set ATARI_DQN_PYTHON to a Python with ale-py==0.12.1)",
            reference::python().to_string_lossy()
        );
    }
    let mut out = String::new();
    if !args.json {
        out += &format!(
            "{:<16} {:>14} {:>14} {:>8}\n",
            "game", "ours frames/s", "ALE frames/s", "ratio"
        );
    }
    for game in &args.games {
        let rom = store.load_or_install(game, |m| eprintln!("note: {m}"))?;
        let ours =
            ale::bench::random_play(&rom.bytes, &rom.md5, Duration::from_secs_f64(args.seconds), 0)
                .with_context(|| format!("cannot run {game}"))?
                .per_second();
        let theirs = if reference {
            let line = reference::run_script(
                "tools/ale_bench.py",
                ALE_BENCH,
                &["--game".into(), game.clone(), "--seconds".into(), args.seconds.to_string()],
            )?;
            reference::json_number(&line, "frames_per_s")
        } else {
            None
        };
        if args.json {
            let ale = theirs.map_or("null".into(), |t| format!("{t:.1}"));
            let ratio = theirs.map_or("null".into(), |t| format!("{:.3}", ours / t));
            out += &format!(
                "{{\"game\": \"{game}\", \"frames_per_s\": {ours:.1}, \"ale_frames_per_s\": {ale}, \"ratio\": {ratio}}}\n"
            );
        } else {
            let (ale, ratio) = match theirs {
                Some(t) => (format!("{t:.0}"), format!("{:.2}x", ours / t)),
                None => ("-".into(), "-".into()),
            };
            out += &format!("{game:<16} {ours:>14.0} {ale:>14} {ratio:>8}\n");
        }
        emit(&std::mem::take(&mut out))?;
    }
    Ok(())
}
