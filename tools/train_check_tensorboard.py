"""Checks that TensorBoard reads a training run's event file and that it agrees with metrics.csv.

    /work/refenv/bin/python tools/train_check_tensorboard.py RUN_DIR

Loads the run's `events.out.tfevents.*` with TensorBoard's own EventAccumulator (the loader
behind its web UI), then compares every scalar with the matching metrics.csv row: same step,
same value (as float32). Prints a JSON summary; exits 1 on any mismatch.
"""

import csv
import glob
import json
import os
import struct
import sys

from tensorboard.backend.event_processing.event_accumulator import EventAccumulator


def f32(x):
    return struct.unpack("<f", struct.pack("<f", float(x)))[0]


def main():
    run = sys.argv[1]
    files = glob.glob(os.path.join(run, "events.out.tfevents.*"))
    if len(files) != 1:
        sys.exit(f"expected one event file in {run}, found {files}")
    acc = EventAccumulator(files[0], size_guidance={"scalars": 0})
    acc.Reload()
    tags = acc.Tags()["scalars"]
    want = {
        "game": [("charts/episodic_return", "return"), ("charts/episodic_length", "length"), ("charts/epsilon", "epsilon")],
        "train": [("losses/td_loss", "loss"), ("losses/q_values", "mean_q"), ("charts/SPS", "steps_per_s")],
    }
    expected = {tag: [] for rows in want.values() for tag, _ in rows}
    with open(os.path.join(run, "metrics.csv")) as f:
        for row in csv.DictReader(f):
            for tag, column in want[row["kind"]]:
                expected[tag].append((int(row["step"]), f32(row[column])))
    problems = []
    counts = {}
    for tag, rows in expected.items():
        got = [(e.step, e.value) for e in acc.Scalars(tag)] if tag in tags else []
        counts[tag] = len(got)
        if len(got) != len(rows):
            problems.append(f"{tag}: {len(got)} events, {len(rows)} CSV rows")
            continue
        for (gs, gv), (ws, wv) in zip(got, rows):
            # steps/s is rounded to 0.1 in the CSV; everything else must be equal.
            tol = 0.051 if tag == "charts/SPS" else 0.0
            if gs != ws or abs(gv - wv) > tol:
                problems.append(f"{tag}: event ({gs}, {gv}) vs CSV ({ws}, {wv})")
                break
    print(json.dumps({"event_file": os.path.basename(files[0]), "tags": sorted(tags), "events": counts, "problems": problems}))
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
