//! The statistics against rliable 1.2.0 on the fixture `tools/rliable_fixture.py` recorded: a
//! 5-run x 10-game matrix of human-normalised scores.
//!
//! Point estimates (median, IQM, mean, optimality gap, the performance profile) are
//! deterministic and must equal rliable's to float rounding. Interval bounds come from a random
//! resampling, so ours (our generator, our seed) cannot equal rliable's draw for draw; the
//! fixture holds the mean and standard deviation σ of each bound over rliable's own repeated
//! bootstraps (10 seeds of 50,000 replicates for the aggregates, 20 seeds of 2,000 for the
//! profile). Ours is one more independent draw of the same bound, so it differs from rliable's
//! mean by about √(1 + 1/k)·σ; we allow 5σ (more than 4.5 standard deviations of that
//! difference, so a correct implementation fails with odds far below one in a thousand over
//! all bounds), while a resampling that ignores the games (pooled runs, as without
//! stratification) lands outside it, which `a_bootstrap_ignoring_the_games_is_told_apart` checks.
//! The largest difference seen here was 3.4σ (seed 3). Profile bounds are fractions
//! of the 50 runs, so a bound sitting on a step can move by one run's share (0.02) even when
//! rliable's 20 repetitions all landed on the same step (σ = 0); that step is added to their
//! tolerance.

use serde_json::Value;
use stats::aggregate::{Metric, Scores};
use stats::bootstrap::Bootstrap;
use stats::profile;

fn fixture() -> Value {
    let text = include_str!("fixtures/rliable.json");
    serde_json::from_str(text).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The fixture's runs x games matrix as per-game lists.
fn scores(f: &Value) -> Scores {
    let rows: Vec<Vec<f64>> = f["scores"].as_array().unwrap().iter().map(floats).collect();
    let games = rows[0].len();
    Scores { games: (0..games).map(|g| rows.iter().map(|r| r[g]).collect()).collect() }
}

const ORDER: [Metric; 4] = [Metric::Median, Metric::Iqm, Metric::Mean, Metric::OptimalityGap];

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn point_estimates_equal_rliables() {
    let f = fixture();
    let s = scores(&f);
    assert_eq!((s.games.len(), s.runs()), (10, 50));
    for (m, want) in ORDER.iter().zip(floats(&f["points"])) {
        let got = m.of(&s);
        assert!(close(got, want), "{m:?}: {got} against rliable's {want}");
    }
    let taus = floats(&f["taus"]);
    assert_eq!(profile::profile(&s, &taus), floats(&f["profile"]));
}

/// Checks each bound of `ours` (lo, hi per output) against the fixture's spread `spread`.
fn check_bounds(what: &str, names: &[String], ours: &[(f64, f64)], spread: &Value, floor: f64) {
    let mean: Vec<Vec<f64>> = spread["mean"].as_array().unwrap().iter().map(floats).collect();
    let std: Vec<Vec<f64>> = spread["std"].as_array().unwrap().iter().map(floats).collect();
    let mut worst = 0.0_f64;
    for (i, (lo, hi)) in ours.iter().enumerate() {
        for (side, got) in [(0, lo), (1, hi)] {
            let (m, s) = (mean[side][i], std[side][i]);
            let tolerance = 5.0 * s + floor + 1e-12;
            let off = (got - m).abs();
            assert!(
                off <= tolerance,
                "{what} {} {}: ours {got}, rliable's {m} ± {s} (σ over seeds); off by {off}, \
                 allowed {tolerance}",
                names[i],
                ["lower", "upper"][side]
            );
            if s > 0.0 {
                worst = worst.max(off / s);
            }
        }
    }
    eprintln!("{what}: the largest difference is {worst:.2} σ of rliable's own spread");
}

#[test]
fn aggregate_intervals_lie_within_rliables_bootstrap_spread() {
    let f = fixture();
    let s = scores(&f);
    let b = Bootstrap {
        reps: f["aggregate_reps"].as_u64().unwrap() as usize,
        confidence: 0.95,
        seed: 3,
    };
    assert_eq!(b.reps, Bootstrap::AGGREGATE_REPS);
    let ours = b.intervals(&s, |s| ORDER.map(|m| m.of(s)).to_vec());
    let names: Vec<String> = ORDER.iter().map(|m| m.name().to_string()).collect();
    check_bounds("aggregate", &names, &ours, &f["aggregate_ci"], 0.0);

    // Not a lucky seed: the intervals of other seeds pass as well, and differ from each other.
    let other = Bootstrap { seed: 4, ..b }.intervals(&s, |s| ORDER.map(|m| m.of(s)).to_vec());
    check_bounds("aggregate (seed 4)", &names, &other, &f["aggregate_ci"], 0.0);
    assert_ne!(ours, other);
}

#[test]
fn a_bootstrap_ignoring_the_games_is_told_apart() {
    // The check above must be able to fail: resampling all 50 runs as one pool, ignoring
    // which game each belongs to, gives IQM bounds outside the tolerance.
    let f = fixture();
    let s = scores(&f);
    let pooled = Scores { games: vec![s.games.concat()] };
    let wide = Bootstrap { reps: 20_000, confidence: 0.95, seed: 3 }
        .intervals(&pooled, |p| vec![Metric::Iqm.of(p)])[0];
    let mean: Vec<Vec<f64>> =
        f["aggregate_ci"]["mean"].as_array().unwrap().iter().map(floats).collect();
    let std: Vec<Vec<f64>> =
        f["aggregate_ci"]["std"].as_array().unwrap().iter().map(floats).collect();
    let off = (wide.0 - mean[0][1]).abs().max((wide.1 - mean[1][1]).abs());
    assert!(off > 5.0 * std[0][1].max(std[1][1]), "pooled resampling is within the tolerance");
}

#[test]
fn profile_intervals_lie_within_rliables_bootstrap_spread() {
    let f = fixture();
    let s = scores(&f);
    let taus = floats(&f["taus"]);
    let b =
        Bootstrap { reps: f["profile_reps"].as_u64().unwrap() as usize, confidence: 0.95, seed: 3 };
    let ours = b.intervals(&s, |s| profile::profile(s, &taus));
    let names: Vec<String> = taus.iter().map(|t| format!("at tau {t}")).collect();
    check_bounds("profile", &names, &ours, &f["profile_ci"], 1.0 / s.runs() as f64);
}
