//! `atari-dqn summarize` on run directories made here with known scores: the per-game table,
//! the human-normalised aggregates and the `--json` line, the files and figures, grouping by
//! configuration, and what is not a run.

use crate::output;
use std::fs;
use std::path::Path;

/// A run directory as `train` and the sweep leave it: config.toml, metrics.csv with the given
/// training games (one every 100 steps), and eval.json with `eval` as its mean score.
fn make_run(dir: &Path, game: &str, seed: u64, extra: &[&str], games: &[f64], eval: Option<f64>) {
    fs::create_dir_all(dir).unwrap();
    let mut c = dqn::Config::preset("report-run1").unwrap();
    let mut overrides = vec![format!("game={game}"), format!("seed={seed}")];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    c.apply_overrides(&overrides).unwrap();
    fs::write(dir.join("config.toml"), c.to_toml()).unwrap();
    let mut csv = String::from(dqn::metrics::CSV_HEADER);
    for (i, g) in games.iter().enumerate() {
        csv.push_str(&format!("game,{},{g},50,0.5,,,,{}\n", (i + 1) * 100, i));
    }
    fs::write(dir.join("metrics.csv"), csv).unwrap();
    if let Some(mean) = eval {
        let json = format!(
            "{{\"mean\": {mean}, \"std\": 1.0, \"min\": {mean}, \"max\": {mean}, \"episodes\": 10, \
             \"epsilon\": 0.05, \"seed\": 0}}\n"
        );
        fs::write(dir.join("eval.json"), json).unwrap();
    }
}

fn last_json(out: &str) -> serde_json::Value {
    serde_json::from_str(out.lines().last().unwrap()).unwrap()
}

#[test]
fn a_sweep_root_is_summarised_with_known_numbers() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    // Breakout: random 1.7, human 30.5; Pong: random -20.7, human 14.6.
    // Normalised: breakout 1.7 -> 0, 30.5 -> 1, 59.3 -> 2; pong -20.7 -> 0, -3.05 -> 0.5,
    // 14.6 -> 1.
    for (seed, score) in [(1, 1.7), (2, 30.5), (3, 59.3)] {
        make_run(
            &r.join(format!("breakout/seed-{seed}")),
            "breakout",
            seed,
            &[],
            &[1.0, 2.0, 3.0, 7.0],
            Some(score),
        );
    }
    for (seed, score) in [(1, -20.7), (2, -3.05), (3, 14.6)] {
        make_run(
            &r.join(format!("pong/seed-{seed}")),
            "pong",
            seed,
            &[],
            &[-21.0, -20.0],
            Some(score),
        );
    }
    let (ok, out, err) =
        output(&["summarize", r.to_str().unwrap(), "--json", "--last", "2", "--reps", "2000"]);
    assert!(ok, "{out}{err}");
    // Breakout's final evaluations: mean 30.5, population std of 1.7, 30.5, 59.3 = 23.515...
    assert!(
        out.contains("| Breakout | 1, 2, 3 | 30.5 ± 23.5 | 5.0 ± 0.0 | 1.000 ± 0.816 |"),
        "{out}"
    );
    assert!(
        out.contains("| Pong | 1, 2, 3 | -3.1 ± 14.4 | -20.5 ± 0.0 | 0.500 ± 0.408 |"),
        "{out}"
    );
    let line = last_json(&out);
    let keys: Vec<&str> = line.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(keys, ["games", "iqm", "iqm_ci", "mean", "median", "runs"]); // serde_json sorts
    assert!(
        out.lines().last().unwrap().starts_with("{\"games\": 2, \"runs\": 6, \"median\": "),
        "{out}"
    );
    assert_eq!(line["games"], 2);
    assert_eq!(line["runs"], 6);
    // Game means 1.0 and 0.5: mean 0.75, median 0.75. Pooled 0, 0, 0.5, 1, 1, 2: one cut from
    // each end leaves 0, 0.5, 1, 1, whose mean is 0.625.
    let num = |k: &str| line[k].as_f64().unwrap();
    assert!((num("mean") - 0.75).abs() < 1e-12 && (num("median") - 0.75).abs() < 1e-12, "{line}");
    assert!((num("iqm") - 0.625).abs() < 1e-12, "{line}");
    let ci: Vec<f64> =
        line["iqm_ci"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(ci[0] < 0.625 && 0.625 < ci[1] && ci[0] >= 0.0 && ci[1] <= 2.0, "{ci:?}");
    assert!(out.contains("| optimality gap | 0.417 |"), "1 - mean(min(s, 1)) = 1 - 3.5/6:\n{out}");

    let dir = r.join("summary");
    for f in [
        "summary.md",
        "summary.csv",
        "summary.json",
        "iqm.png",
        "profile.png",
        "curves-breakout.png",
        "curves-pong.png",
    ] {
        let bytes = fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        if f.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f}");
        }
    }
    let csv = fs::read_to_string(dir.join("summary.csv")).unwrap();
    assert!(csv.lines().any(|l| l.starts_with("all runs,breakout,3,30.5,")), "{csv}");
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["runs"].as_array().unwrap().len(), 6);
    let profile = &json["overall"]["profile"];
    assert_eq!(profile[0], 4.0 / 6.0, "two of six runs are at 0, not above it");

    // The same seed gives the same intervals.
    let (_, again, _) =
        output(&["summarize", r.to_str().unwrap(), "--json", "--last", "2", "--reps", "2000"]);
    assert_eq!(last_json(&again), line);
}

#[test]
fn configurations_are_grouped_and_gaps_are_noted() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    for seed in [1, 2] {
        make_run(&r.join(format!("a{seed}")), "breakout", seed, &[], &[3.0], Some(30.5));
        let lr = ["learning_rate=0.001"];
        make_run(&r.join(format!("b{seed}")), "breakout", seed, &lr, &[3.0], Some(1.7));
    }
    // Outside the Atari-57 set, and a run without its final evaluation.
    make_run(&r.join("c"), "adventure", 1, &[], &[0.0], Some(0.0));
    make_run(&r.join("d"), "breakout", 3, &[], &[4.0], None);
    let (ok, out, err) = output(&["summarize", r.to_str().unwrap(), "--json", "--reps", "500"]);
    assert!(ok, "{out}{err}");
    assert!(out.contains("### learning_rate=0.000125 (4 runs)"), "{out}");
    assert!(out.contains("### learning_rate=0.001 (2 runs)"), "{out}");
    assert!(out.contains("### all configurations pooled"), "{out}");
    assert!(out.contains("1 run(s) have no final evaluation"), "{out}");
    assert!(out.contains("no human and random reference scores for adventure"), "{out}");
    let line = last_json(&out);
    // Pooled over configurations: breakout's four evaluated runs, 1, 1, 0, 0.
    assert_eq!((line["games"].as_u64(), line["runs"].as_u64()), (Some(1), Some(4)));
    assert!((line["mean"].as_f64().unwrap() - 0.5).abs() < 1e-12, "{line}");
}

#[test]
fn what_is_not_a_run_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let empty = root.path().join("empty");
    fs::create_dir(&empty).unwrap();
    let (ok, _, err) = output(&["summarize", empty.to_str().unwrap()]);
    assert!(!ok && err.contains("no run directory (a directory with config.toml)"), "{err}");
    let (ok, _, err) = output(&["summarize", root.path().join("nope").to_str().unwrap()]);
    assert!(!ok && err.contains("not a directory"), "{err}");
    let run = root.path().join("run");
    make_run(&run, "pong", 1, &[], &[1.0], None);
    fs::write(run.join("eval.json"), "not json").unwrap();
    let (ok, _, err) = output(&["summarize", run.to_str().unwrap()]);
    assert!(!ok && err.contains("eval.json") && err.contains("atari-dqn eval --json"), "{err}");
}

#[test]
fn impossible_evaluations_and_bounds_are_refused_with_what_is_allowed() {
    let root = tempfile::tempdir().unwrap();
    let run = root.path().join("run");
    make_run(&run, "breakout", 1, &[], &[1.0, 2.0], Some(5.0));
    let dir = root.path().to_str().unwrap();
    for (json, why) in [
        (r#"{"mean": 5, "std": -1, "min": 5, "max": 5, "episodes": 10}"#, "has std -1"),
        (r#"{"mean": 5, "std": 1, "min": 5, "max": 5, "episodes": 0}"#, "has 0 episodes"),
        (r#"{"mean": 9, "std": 1, "min": 5, "max": 6, "episodes": 3}"#, "outside its min 5"),
    ] {
        fs::write(run.join("eval.json"), json).unwrap();
        let (ok, _, err) = output(&["summarize", dir]);
        assert!(!ok, "{json}");
        assert!(err.contains(why) && err.contains("eval.json"), "{json}: {err}");
    }
    make_run(&run, "breakout", 1, &[], &[1.0, 2.0], Some(5.0));
    for reps in ["18446744073709551615", "1000000000000", "0", "-1"] {
        let (ok, _, err) = output(&["summarize", dir, "--reps", reps]);
        assert!(!ok && err.contains("is not in 1..=1000000"), "--reps {reps}: {err}");
    }
    let (ok, _, err) = output(&["summarize", dir, "--seed", "-1"]);
    assert!(!ok && err.contains("-1 is not in 0..=18446744073709551615"), "{err}");
    let (ok, _, err) = output(&["emulate", "--game", "pong", "--mode", "-1"]);
    assert!(!ok && err.contains("-1 is not in 0..=4294967295"), "{err}");
    let (ok, _, err) = output(&["sweep", "spec.toml", "--task", "-1"]);
    assert!(!ok && err.contains("-1 is not in 0..=4294967295"), "{err}");
}
