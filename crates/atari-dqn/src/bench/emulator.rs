//! `atari-dqn bench emulator`: our emulator against ALE's, game by game.
//!
//! Two figures for ours: every frame drawn, the same work as ALE's `act` (which always draws);
//! and no frame drawn, as a frame-skipping caller that never looks at these screens gets it
//! (emulation, collisions and rewards unchanged; see `Ale::set_drawing`).

use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;

use crate::output::emit;
use crate::reference;

const ALE_BENCH: &str = include_str!("../../../../tools/ale_bench.py");

#[derive(Args)]
pub struct EmulatorArgs {
    /// Games to measure: ALE ids and named sets (`dqn7`, the seven games of the DQN paper;
    /// `atari57`; `dqn49`, the 49 of the Nature DQN; `atari100k`, the 26 of Atari 100k; `all`,
    /// every game ALE registers), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "dqn7")]
    games: Vec<String>,
    /// Seconds of emulation per game and per measurement (above 0, at most a day).
    #[arg(long, default_value_t = 5.0, value_parser = super::seconds, allow_negative_numbers = true)]
    seconds: f64,
    /// Skip ALE even when ale-py is installed.
    #[arg(long)]
    no_reference: bool,
    /// One JSON line per game instead of a table.
    #[arg(long)]
    json: bool,
}

fn ratio(ours: f64, theirs: Option<f64>) -> String {
    theirs.map_or("-".into(), |t| format!("{:.2}x", ours / t))
}

pub fn run(args: EmulatorArgs) -> Result<()> {
    let store = atari_roms::RomDir::default_location();
    let reference = !args.no_reference && reference::has_module("ale_py");
    if !reference && !args.no_reference && !args.json {
        say!(
            "note: ale-py is not importable by {}; measuring ours only (set ATARI_DQN_PYTHON to a Python with ale-py==0.12.1, e.g. the .venv/bin/python that tools/make_venv.sh builds)",
            reference::python().to_string_lossy()
        );
    }
    if !args.json {
        emit(&format!(
            "frames/s on one core, random actions\n{:<16} {:>10} {:>10} {:>10} {:>8} {:>8}\n",
            "game", "drawn", "undrawn", "ALE", "drawn", "undrawn"
        ))?;
    }
    let duration = Duration::from_secs_f64(args.seconds);
    let games = expand_sets(&args.games);
    let (mut ratios, mut names) = (Vec::new(), Vec::new());
    for game in &games {
        // Any id form names the game; the table and the reference use ALE's id (the
        // emulator benchmark plays raw frames, so an id's env settings do not apply).
        let game = &atari_roms::parse_game_id(game)?.rom.id.to_string();
        let rom = store.load_or_install(game, |m| say!("note: {m}"))?;
        let play = |draw| {
            ale::bench::random_play(&rom.bytes, &rom.md5, duration, 0, draw)
                .with_context(|| format!("cannot run {game}"))
                .map(|t| t.per_second())
        };
        let drawn = play(true)?;
        let undrawn = play(false)?;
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
        let line = if args.json {
            let num = |v: Option<f64>, digits: usize| {
                v.map_or("null".into(), |v| format!("{v:.digits$}"))
            };
            format!(
                "{{\"game\": \"{game}\", \"frames_per_s\": {drawn:.1}, \"frames_per_s_undrawn\": {undrawn:.1}, \"ale_frames_per_s\": {}, \"ratio\": {}, \"ratio_undrawn\": {}}}\n",
                num(theirs, 1),
                num(theirs.map(|t| drawn / t), 3),
                num(theirs.map(|t| undrawn / t), 3),
            )
        } else {
            format!(
                "{game:<16} {drawn:>10.0} {undrawn:>10.0} {:>10} {:>8} {:>8}\n",
                theirs.map_or("-".into(), |t| format!("{t:.0}")),
                ratio(drawn, theirs),
                ratio(undrawn, theirs),
            )
        };
        emit(&line)?;
        if let Some(t) = theirs {
            ratios.push(drawn / t);
            names.push(game.clone());
        }
    }
    if ratios.len() > 1 {
        let (slowest, worst) = ratios
            .iter()
            .zip(&names)
            .min_by(|a, b| a.0.total_cmp(b.0))
            .map(|(r, n)| (n.clone(), *r))
            .expect("two or more ratios");
        let summary = if args.json {
            format!(
                "{{\"games\": {}, \"median_ratio\": {:.3}, \"min_ratio\": {worst:.3}, \"slowest\": \"{slowest}\"}}\n",
                ratios.len(),
                super::median(ratios.clone()),
            )
        } else {
            format!(
                "{} games, drawn vs ALE: median {:.2}x, lowest {worst:.2}x ({slowest})\n",
                ratios.len(),
                super::median(ratios.clone()),
            )
        };
        emit(&summary)?;
    }
    Ok(())
}

/// The games named on the command line, with the named sets spelled out, in order and
/// without repeats.
fn expand_sets(args: &[String]) -> Vec<String> {
    let mut games: Vec<String> = Vec::new();
    for arg in args {
        let expanded = atari_roms::sets::named(arg)
            .map(|set| set.iter().map(|g| g.to_string()).collect())
            .unwrap_or_else(|| vec![arg.clone()]);
        for g in expanded {
            if !games.contains(&g) {
                games.push(g);
            }
        }
    }
    games
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_sets_expand_in_order_without_repeats() {
        let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(expand_sets(&args(&["pong", "dqn7"]))[..2], args(&["pong", "beam_rider"]));
        assert_eq!(expand_sets(&args(&["dqn7"])).len(), 7);
        assert_eq!(expand_sets(&args(&["atari57", "breakout"])).len(), 57);
        assert_eq!(expand_sets(&args(&["all"])).len(), 104);
        assert_eq!(expand_sets(&args(&["alien"])), args(&["alien"]));
    }
}
