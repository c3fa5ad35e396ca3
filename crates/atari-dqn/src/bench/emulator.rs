//! `atari-dqn bench emulator`: our emulator against ALE's, game by game.
//!
//! Two figures for ours: every frame drawn, the same work as ALE's `act` (which always draws);
//! and no frame drawn, as a frame-skipping caller that never looks at these screens gets it
//! (emulation, collisions and rewards unchanged; see `Ale::set_drawing`).
//!
//! A shared machine's speed drifts by more than the differences measured (2x within minutes
//! on the 2-core VMs this project is built on), so each game is measured in rounds, each of
//! them ours drawn, ours undrawn and ALE back to back: a game's ratios are the medians of
//! the rounds' own ratios, which a drift between rounds does not bias. A first measurement,
//! not counted, lets the machine's clock come up to speed.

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
    /// Seconds of emulation per measurement: each round of a game measures ours drawn, ours
    /// undrawn and ALE for this long each (above 0, at most a day).
    #[arg(long, default_value_t = 2.0, value_parser = super::seconds, allow_negative_numbers = true)]
    seconds: f64,
    /// Rounds per game; frames/s are the rounds' medians and ratios the medians of the
    /// rounds' ratios (1 to 100).
    #[arg(long, default_value_t = 3, value_parser = super::rounds, allow_negative_numbers = true)]
    rounds: usize,
    /// Skip ALE even when ale-py is installed.
    #[arg(long)]
    no_reference: bool,
    /// One JSON line per game instead of a table.
    #[arg(long)]
    json: bool,
}

/// One round of a game: ours drawn and undrawn, and ALE's (when it ran), in frames/s.
struct Round {
    drawn: f64,
    undrawn: f64,
    theirs: Option<f64>,
}

/// A game's figures over its rounds: the medians of each rate, and the medians of the
/// rounds' own ratios (not the ratio of the medians: a round's three measurements are taken
/// back to back, so its ratio is the one a drifting machine speed does not move).
#[derive(Debug, PartialEq)]
struct Summary {
    drawn: f64,
    undrawn: f64,
    theirs: Option<f64>,
    ratio_drawn: Option<f64>,
    ratio_undrawn: Option<f64>,
}

fn summarize(rounds: &[Round]) -> Summary {
    let ours = |f: fn(&Round) -> f64| super::median(rounds.iter().map(f).collect());
    // `None` unless every round has ALE's figure.
    let of_theirs = |f: fn(&Round, f64) -> f64| {
        let values: Option<Vec<f64>> = rounds.iter().map(|r| r.theirs.map(|t| f(r, t))).collect();
        values.map(super::median)
    };
    Summary {
        drawn: ours(|r| r.drawn),
        undrawn: ours(|r| r.undrawn),
        theirs: of_theirs(|_, t| t),
        ratio_drawn: of_theirs(|r, t| r.drawn / t),
        ratio_undrawn: of_theirs(|r, t| r.undrawn / t),
    }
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
    // Any id form names the game; the table and the reference use ALE's id (the emulator
    // benchmark plays raw frames, so an id's env settings do not apply). Every id is checked
    // before anything is measured.
    let games = expand_sets(&args.games)
        .iter()
        .map(|g| Ok(atari_roms::parse_game_id(g)?.rom.id.to_string()))
        .collect::<Result<Vec<String>>>()?;
    if !args.json {
        emit(&format!(
            "frames/s on one core, random actions\n{:<16} {:>10} {:>10} {:>10} {:>8} {:>8}\n",
            "game", "drawn", "undrawn", "ALE", "drawn", "undrawn"
        ))?;
    }
    let duration = Duration::from_secs_f64(args.seconds);
    let (mut ratios, mut names) = (Vec::new(), Vec::new());
    for (game_index, game) in games.iter().enumerate() {
        let rom = store.load_or_install(game, |m| say!("note: {m}"))?;
        let play = |draw| {
            ale::bench::random_play(&rom.bytes, &rom.md5, duration, 0, draw)
                .with_context(|| format!("cannot run {game}"))
                .map(|t| t.per_second())
        };
        if game_index == 0 {
            // The VMs this is measured on run slower for the first second or so of load: one
            // measurement before the first round is not counted.
            play(true)?;
        }
        let mut rounds = Vec::with_capacity(args.rounds);
        for _ in 0..args.rounds {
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
            rounds.push(Round { drawn, undrawn, theirs });
        }
        let Summary { drawn, undrawn, theirs, ratio_drawn, ratio_undrawn } = summarize(&rounds);
        let line = if args.json {
            let num = |v: Option<f64>, digits: usize| {
                v.map_or("null".into(), |v| format!("{v:.digits$}"))
            };
            format!(
                "{{\"game\": \"{game}\", \"rounds\": {}, \"frames_per_s\": {drawn:.1}, \"frames_per_s_undrawn\": {undrawn:.1}, \"ale_frames_per_s\": {}, \"ratio\": {}, \"ratio_undrawn\": {}}}\n",
                rounds.len(),
                num(theirs, 1),
                num(ratio_drawn, 3),
                num(ratio_undrawn, 3),
            )
        } else {
            let ratio = |r: Option<f64>| r.map_or("-".into(), |r| format!("{r:.2}x"));
            format!(
                "{game:<16} {drawn:>10.0} {undrawn:>10.0} {:>10} {:>8} {:>8}\n",
                theirs.map_or("-".into(), |t| format!("{t:.0}")),
                ratio(ratio_drawn),
                ratio(ratio_undrawn),
            )
        };
        emit(&line)?;
        if let Some(r) = ratio_drawn {
            ratios.push(r);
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
    fn ratios_are_the_medians_of_each_rounds_own() {
        let round = |drawn, undrawn, theirs| Round { drawn, undrawn, theirs };
        // The machine slows down 2x in the second round and 4x in the third: every round
        // says ours is 2x drawn and 3x undrawn, though the medians of the rates say 2x and 2x.
        let rounds = [
            round(200.0, 300.0, Some(100.0)),
            round(100.0, 150.0, Some(50.0)),
            round(50.0, 75.0, Some(25.0)),
        ];
        let s = summarize(&rounds);
        assert_eq!((s.drawn, s.undrawn, s.theirs), (100.0, 150.0, Some(50.0)));
        assert_eq!((s.ratio_drawn, s.ratio_undrawn), (Some(2.0), Some(3.0)));
        let rounds = [round(10.0, 30.0, Some(20.0)), round(40.0, 20.0, Some(10.0))];
        let s = summarize(&rounds);
        assert_eq!((s.ratio_drawn, s.ratio_undrawn), (Some(2.25), Some(1.75)));
        // Without ALE, no ratio.
        let s = summarize(&[round(10.0, 20.0, None), round(30.0, 40.0, None)]);
        assert_eq!(
            s,
            Summary {
                drawn: 20.0,
                undrawn: 30.0,
                theirs: None,
                ratio_drawn: None,
                ratio_undrawn: None
            }
        );
    }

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
