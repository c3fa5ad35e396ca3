//! Replays ale-py 0.12.1's compact traces of every game (tools/ale_traces.py --games): for each
//! frame the reward, lives, game over and hashes of RAM and screen must equal ALE's, across a
//! game over and ALE's reset, and what the game reports (action sets, modes, difficulties)
//! must equal what ALE reports. Each trace is a test of its own, `games::trace::<file name>`
//! (made by build.rs): `cargo test --release -p ale --test suite breakout` replays Breakout's.

use std::path::{Path, PathBuf};

use ale::{games, Action, Ale, AleSettings};

struct Trace {
    name: String,
    header: serde_json::Value,
    body: String,
}

fn traces_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/games")
}

fn load(path: &Path) -> Trace {
    let text = test_support::read_fixture_text(path);
    let (head, body) = text.split_once('\n').expect("a header line");
    let name = path.file_name().unwrap().to_str().unwrap().trim_end_matches(".trace.z").to_string();
    Trace { name, header: serde_json::from_str(head).expect("a JSON header"), body: body.into() }
}

fn all_traces() -> Vec<Trace> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(traces_dir())
        .expect("the traces directory")
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_str().unwrap().ends_with(".trace.z"))
        .collect();
    paths.sort();
    paths.iter().map(|p| load(p)).collect()
}

fn ids(v: &serde_json::Value) -> Vec<u32> {
    v.as_array().expect("a list").iter().map(|x| x.as_u64().unwrap() as u32).collect()
}

use test_support::rom;

/// CRC-32 of `bytes`, low 16 bits (what the traces keep).
fn hash16(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes) & 0xffff
}

/// Replays one trace; the error names the first frame and field that differ.
fn replay(t: &Trace) -> Result<(usize, usize), String> {
    let id = t.header["game"].as_str().unwrap();
    let md5 = t.header["md5"].as_str().unwrap();
    let rom = rom(id);
    assert_eq!(rom.md5, md5, "{}: the installed ROM is not the one traced", t.name);
    let settings = AleSettings {
        random_seed: 0,
        repeat_action_probability: 0.0,
        mode: Some(t.header["mode"].as_u64().unwrap() as u32),
        difficulty: t.header["difficulty"].as_u64().unwrap() as u32,
        ..Default::default()
    };
    let mut ale = Ale::new(&rom.bytes, &rom.md5, settings).map_err(|e| e.to_string())?;
    let action_ids = |set: Vec<Action>| set.iter().map(|a| a.id() as u32).collect::<Vec<_>>();
    for (what, ours, theirs) in [
        ("minimal action set", action_ids(ale.minimal_action_set()), ids(&t.header["minimal"])),
        ("legal action set", action_ids(ale.legal_action_set()), ids(&t.header["legal"])),
        ("modes", ale.game().modes(), ids(&t.header["modes"])),
        ("difficulties", ale.game().difficulties(), ids(&t.header["difficulties"])),
    ] {
        if ours != theirs {
            return Err(format!("{what}: ours {ours:?} vs ALE {theirs:?}"));
        }
    }
    ale.reset_game().map_err(|e| e.to_string())?;
    let (mut frames, mut resets) = (0, 0);
    for line in t.body.lines() {
        if line == "R" {
            if !ale.is_terminal() {
                return Err(format!(
                    "ALE reset after frame {} but the game is not over here",
                    frames - 1
                ));
            }
            ale.reset_game().map_err(|e| e.to_string())?;
            resets += 1;
            continue;
        }
        let f: Vec<&str> = line.split(' ').collect();
        let a: u8 = f[0].parse().unwrap();
        let reward = ale.act(Action::from_id(a).unwrap(), 1.0);
        let hash = u32::from_str_radix(f[4], 16).unwrap();
        let ours = [
            ("reward", reward.to_string(), f[1].to_string()),
            ("lives", ale.lives().to_string(), f[2].to_string()),
            ("game over", (ale.is_terminal() as u8).to_string(), f[3].to_string()),
            ("RAM", format!("{:04x}", hash16(ale.ram())), format!("{:04x}", hash >> 16)),
            (
                "screen",
                format!("{:04x}", hash16(ale.screen_exact())),
                format!("{:04x}", hash & 0xffff),
            ),
        ];
        for (field, o, e) in ours {
            if o != e {
                return Err(format!("frame {frames} (action {a}): {field} ours {o} vs ALE {e}"));
            }
        }
        frames += 1;
    }
    Ok((frames, resets))
}

/// Replays the trace `tests/games/<name>.trace.z`, failing with the first difference.
fn replay_named(name: &str) {
    let t = load(&traces_dir().join(format!("{name}.trace.z")));
    let id = t.header["game"].as_str().expect("the traced game's id");
    assert!(games::for_id(id).is_some(), "{name}: no rules for {id}");
    match replay(&t) {
        Ok((frames, resets)) => {
            eprintln!("{name}: {frames} frames, {resets} game overs identical to ALE")
        }
        Err(e) => panic!("{name} differs from ALE: {e}"),
    }
}

/// One test per trace, `trace::<name>`.
mod trace {
    use super::replay_named;
    include!(concat!(env!("OUT_DIR"), "/traces.rs"));
}

/// Every game ALE 0.12.1 registers has rules here and a trace that proves them, and at
/// least a few games are traced in a non-default mode.
#[test]
fn every_ale_game_has_rules_and_a_trace() {
    let traces = all_traces();
    let all = atari_roms::sets::named("all").expect("the set of every game");
    assert_eq!(all.len(), 104);
    for id in &all {
        assert!(games::for_id(id).is_some(), "{id} has no rules");
        assert!(
            traces.iter().any(|t| t.header["game"] == *id && t.name == *id),
            "{id} has no trace in tests/games (run tools/ale_traces.py --games)"
        );
    }
    assert_eq!(games::GAMES.len(), all.len(), "a rules entry for a game ALE does not register");
    let modes = traces.iter().filter(|t| t.name.contains("-mode")).count();
    assert!(modes >= 3, "only {modes} traces in a non-default mode");
}
