#!/usr/bin/env python3
"""The reference side of `atari-dqn bench env`: ale-py's AtariVectorEnv doing the work the
Rust side measures.

    .venv/bin/python tools/env_bench_ale.py --game breakout --envs 8 --threads 2 --seconds 3 --seed 0

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)

AtariVectorEnv's defaults are the workload: v5 game settings without sticky actions,
frameskip 4 with max-pooling of the last two frames, ALE grayscale resized to 84x84, stacks of
4, up to 30 no-ops (and FIRE) at reset, clipped rewards, 108,000 frames per episode, next-step
autoreset. Actions are uniformly random, drawn before timing. After a warm-up of a tenth of
the time it steps for --seconds and prints one JSON line,
    {"envs": 8, "threads": 2, "steps": ..., "seconds": ..., "steps_per_s": ...}
counting environment steps (batch steps times --envs).
"""
import argparse
import json
import sys
import time

import ale_py
import numpy as np
from ale_py.vector_env import AtariVectorEnv

PINNED = "0.12.1"
ACTION_ROWS = 1024


def main():
    if ale_py.__version__ != PINNED:
        sys.exit(f"need ale-py {PINNED}, found {ale_py.__version__}")
    p = argparse.ArgumentParser()
    p.add_argument("--game", default="breakout")
    p.add_argument("--envs", type=int, required=True)
    p.add_argument("--threads", type=int, required=True)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()

    envs = AtariVectorEnv(args.game, args.envs, num_threads=args.threads)
    envs.reset(seed=args.seed)
    rng = np.random.default_rng(args.seed)
    actions = rng.integers(0, envs.single_action_space.n, size=(ACTION_ROWS, args.envs))

    def run(seconds):
        steps, i = 0, 0
        start = time.perf_counter()
        while True:
            envs.step(actions[i % ACTION_ROWS])
            i += 1
            steps += args.envs
            elapsed = time.perf_counter() - start
            if elapsed >= seconds:
                return steps, elapsed

    run(args.seconds / 10)
    steps, elapsed = run(args.seconds)
    envs.close()
    print(json.dumps({"envs": args.envs, "threads": args.threads, "steps": steps,
                      "seconds": elapsed, "steps_per_s": steps / elapsed}))


if __name__ == "__main__":
    main()
