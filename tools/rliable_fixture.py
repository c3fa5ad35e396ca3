#!/usr/bin/env python3
"""Writes the rliable reference that `crates/stats/tests/rliable.rs` compares the `stats`
crate against: rliable's point estimates, stratified bootstrap confidence intervals and
performance profile of a fixed score matrix, with the spread of rliable's own intervals over
repeated bootstraps (different seeds), which is the tolerance the test allows ours.

Run from the repository root with rliable 1.2.0 and its pinned dependencies
(tools/requirements-rliable.txt) in a venv of their own:

    python3 -m venv .venv-rliable
    .venv-rliable/bin/pip install -r tools/requirements-rliable.txt
    .venv-rliable/bin/python tools/rliable_fixture.py

The matrix: 5 runs x 10 games of human-normalised scores drawn once from numpy's seeded
generator (a gamma distribution, skewed to the right as Atari scores are, with a few runs near
zero), rounded to 4 decimals so that the fixture's decimal text is the exact input both sides
read. For the aggregates (median, IQM, mean, optimality gap: `rliable.metrics`) it runs
`rly.get_interval_estimates` with rliable's defaults (50,000 replicates, 95%, percentile
method) under AGG_SEEDS seeds; for the performance profile at `TAUS` it runs
`rly.create_performance_profile` (2,000 replicates) under PROFILE_SEEDS seeds. rliable 1.2.0
draws its resamples from numpy's global generator (`np.random.choice`), so each repetition is
seeded with `np.random.seed(s)`. For every interval bound the fixture stores the mean, standard
deviation, minimum and maximum over the repetitions.

Output: crates/stats/tests/fixtures/rliable.json (a few kB). It takes about 7 minutes (rliable
resamples in Python).
"""

import importlib.metadata
import json
import os

import numpy as np
from rliable import library as rly
from rliable import metrics

AGG_SEEDS = 10
PROFILE_SEEDS = 20
RUNS, GAMES = 5, 10
TAUS = [round(t, 10) for t in np.linspace(0.0, 3.0, 31)]
OUT = "crates/stats/tests/fixtures/rliable.json"


def aggregates(x):
    return np.array(
        [
            metrics.aggregate_median(x),
            metrics.aggregate_iqm(x),
            metrics.aggregate_mean(x),
            metrics.aggregate_optimality_gap(x),
        ]
    )


def spread(samples):
    """Per bound: mean, std (ddof 0), min and max over repetitions; samples: reps x 2 x k."""
    s = np.asarray(samples)
    return {
        "mean": s.mean(axis=0).tolist(),
        "std": s.std(axis=0).tolist(),
        "min": s.min(axis=0).tolist(),
        "max": s.max(axis=0).tolist(),
    }


def main():
    version = importlib.metadata.version("rliable")
    assert version == "1.2.0", f"rliable {version}; the fixture is made with 1.2.0"
    rng = np.random.default_rng(20211206)
    scores = np.round(rng.gamma(shape=1.2, scale=0.9, size=(RUNS, GAMES)), 4)
    scores[0, 3] = 0.0  # a run that learned nothing
    score_dict = {"agent": scores}

    points = aggregates(scores)
    agg_cis = []
    for seed in range(AGG_SEEDS):
        np.random.seed(seed)
        _, ci = rly.get_interval_estimates(score_dict, aggregates, reps=50000)
        agg_cis.append(ci["agent"])  # 2 x 4: lower row, upper row

    profile_cis, profile = [], None
    for seed in range(PROFILE_SEEDS):
        np.random.seed(seed)
        prof, ci = rly.create_performance_profile(score_dict, TAUS, reps=2000)
        profile = prof["agent"]
        profile_cis.append(ci["agent"])  # 2 x len(TAUS)

    fixture = {
        "source": "tools/rliable_fixture.py, rliable 1.2.0",
        "scores": scores.tolist(),  # runs x games, as rliable's score matrix
        "metrics": ["median", "iqm", "mean", "optimality_gap"],
        "points": points.tolist(),
        "aggregate_reps": 50000,
        "aggregate_seeds": AGG_SEEDS,
        "aggregate_ci": spread(agg_cis),
        "taus": TAUS,
        "profile": np.asarray(profile).tolist(),
        "profile_reps": 2000,
        "profile_seeds": PROFILE_SEEDS,
        "profile_ci": spread(profile_cis),
    }
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w") as f:
        json.dump(fixture, f, indent=1)
        f.write("\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
