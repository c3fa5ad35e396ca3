//! `atari-dqn bench ...` refusing what it cannot do before it measures anything: durations
//! and counts outside their ranges, and a `--write` destination that cannot be written.

use crate::output;
use std::fs;
use std::time::{Duration, Instant};

#[test]
fn every_duration_and_count_is_checked_before_measuring() {
    let seconds = ["-1", "0", "nan", "inf", "1e30", "86401"];
    let mut cases: Vec<(Vec<&str>, &str)> = Vec::new();
    for command in ["emulator", "env", "learner"] {
        for v in seconds {
            cases.push((vec!["bench", command, "--no-reference", "--seconds", v], "a day"));
        }
    }
    for (command, flag) in [("emulator", "--rounds"), ("env", "--rounds"), ("train", "--rounds")] {
        cases.push((vec!["bench", command, "--no-reference", flag, "0"], "from 1 to 100"));
    }
    cases.push((vec!["bench", "learner", "--threads", "0"], "give a whole number from 1"));
    for flag in ["--steps", "--learning-starts"] {
        cases.push((vec!["bench", "train", flag, "-5"], "give a whole number from"));
    }
    for flag in ["--env-steps", "--train-steps"] {
        cases.push((vec!["bench", "report", flag, "18446744073709551615"], "to 10000000"));
    }
    cases.push((vec!["bench", "report", "--learning-starts", "31"], "from 32 to 10000000"));
    for (args, wanted) in cases {
        let start = Instant::now();
        let (ok, out, err) = output(&args);
        assert!(!ok, "{args:?} ran: {out}{err}");
        let value = args.last().unwrap();
        assert!(err.contains(&format!("invalid value '{value}'")), "{args:?}: {err}");
        assert!(err.contains(wanted), "{args:?}: {err}");
        assert!(start.elapsed() < Duration::from_secs(5), "{args:?} measured something");
    }
}

#[test]
fn report_checks_its_write_destination_before_running_the_benchmarks() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    fs::write(&file, "x").unwrap();
    let small = ["--no-reference", "--env-steps", "1", "--learning-starts", "32"];
    for (dest, wanted) in [
        (file.join("BENCHMARKS.md"), "cannot read"),
        (tmp.path().join("missing").join("BENCHMARKS.md"), "cannot write"),
        (tmp.path().to_path_buf(), "cannot read"),
    ] {
        let mut args = vec!["bench", "report", "--train-steps", "1"];
        args.extend(small);
        args.extend(["--write", dest.to_str().unwrap()]);
        let (ok, out, err) = output(&args);
        assert!(!ok, "{out}{err}");
        assert!(err.contains(wanted) && err.contains(dest.to_str().unwrap()), "{err}");
        assert!(!err.contains("environment only"), "it failed only after measuring: {err}");
    }
    let names: Vec<_> = fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["a-file"], "nothing is left behind");
}

#[test]
fn emulator_takes_every_id_form_and_named_sets() {
    let (ok, out, err) = output(&[
        "bench",
        "emulator",
        "--no-reference",
        "--seconds",
        "0.05",
        "--games",
        "ALE/Pong-v5,BreakoutNoFrameskip-v4",
        "--json",
    ]);
    assert!(ok, "{err}");
    let games: Vec<&str> = out.lines().filter(|l| l.starts_with("{\"game\"")).collect();
    assert_eq!(games.len(), 2, "{out}");
    assert!(games[0].contains("\"game\": \"pong\""), "{out}");
    assert!(games[1].contains("\"game\": \"breakout\""), "{out}");
    let (ok, _, err) =
        output(&["bench", "emulator", "--no-reference", "--seconds", "0.05", "--games", "pogn"]);
    assert!(!ok && err.contains("did you mean pong"), "{err}");
    // A wrong id anywhere in the list is refused before any game is measured.
    let args = ["bench", "emulator", "--no-reference", "--seconds", "5", "--games", "pong,pogn"];
    let start = Instant::now();
    let (ok, out, err) = output(&args);
    assert!(!ok && err.contains("did you mean pong"), "{err}");
    assert!(!out.contains("pong "), "pong was measured first: {out}");
    assert!(start.elapsed() < Duration::from_secs(5), "something was measured");
}

/// `bench train --preset` times any training preset (Rainbow's and DER's print their own
/// steps/s, without the DQN reference loop) on any game (`--game`), breaks a step's time into
/// the loop's parts, and refuses an unknown preset or game before measuring.
#[test]
fn train_times_the_rainbow_and_der_presets() {
    for (preset, game) in [("rainbow", "breakout"), ("der", "road_runner")] {
        let args = [
            "bench",
            "train",
            "--preset",
            preset,
            "--game",
            game,
            "--steps",
            "40",
            "--learning-starts",
            "40",
        ];
        let (ok, out, err) = output(&[&args[..], &["--json"]].concat());
        assert!(ok, "{preset}: {err}");
        let line = out.lines().last().unwrap();
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!((&v["preset"], &v["game"]), (&preset.into(), &game.into()), "{line}");
        let rate = v["steps_per_s"].as_f64().unwrap();
        assert!(rate > 0.0, "{line}");
        assert!(v.get("cleanrl_steps_per_s").is_none(), "{line}");
        assert!(err.contains("timed alone"), "{err}");
        // The parts of a step add up to the step's time (the rest is "other").
        let parts = v["ms_per_step"].as_object().unwrap();
        let keys: Vec<&str> = parts.keys().map(String::as_str).collect();
        for k in ["act", "env", "sample", "update", "priorities", "other"] {
            assert!(keys.contains(&k), "{k} in {line}");
        }
        let sum: f64 = parts.values().map(|x| x.as_f64().unwrap()).sum();
        assert!((sum - 1e3 / rate).abs() < 0.01 * 1e3 / rate + 1e-3, "{sum} vs {rate}: {line}");
        assert!(parts["update"].as_f64().unwrap() > 0.0, "{line}");
    }
    let (ok, _, err) = output(&["bench", "train", "--game", "breakot", "--no-reference"]);
    assert!(!ok && err.contains("did you mean"), "{err}");
    let start = Instant::now();
    let (ok, _, err) = output(&["bench", "train", "--preset", "rainbw", "--no-reference"]);
    assert!(!ok && err.contains("unknown preset `rainbw`") && err.contains("rainbow"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(5));
}
