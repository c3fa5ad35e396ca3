#!/usr/bin/env python3
"""ALE's own emulation speed, the reference of `atari-dqn bench emulator`.

Plays uniformly random actions from the full action set, one `act` (one frame) at a time with
sticky actions off, resetting on game over, for about SECONDS seconds on one core; prints one
JSON line {"game": ..., "frames": ..., "seconds": ..., "frames_per_s": ...}.

    .venv/bin/python tools/ale_bench.py --game breakout --seconds 5

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)
"""
import argparse
import json
import random
import sys
import time

import ale_py
import ale_py.roms

PINNED = "0.12.1"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--game", required=True)
    p.add_argument("--seconds", type=float, default=5.0)
    args = p.parse_args()
    if ale_py.__version__ != PINNED:
        sys.exit(f"need ale-py {PINNED}, found {ale_py.__version__}")
    ale = ale_py.ALEInterface()
    ale.setLoggerMode(ale_py.LoggerMode.Error)
    ale.setInt("random_seed", 0)
    ale.setFloat("repeat_action_probability", 0.0)
    ale.loadROM(str(ale_py.roms.get_rom_path(args.game)))
    actions = ale.getLegalActionSet()
    rng = random.Random(0)
    frames = 0
    start = time.perf_counter()
    while True:
        for _ in range(500):
            ale.act(actions[rng.randrange(len(actions))])
            frames += 1
            if ale.game_over():
                ale.reset_game()
        elapsed = time.perf_counter() - start
        if elapsed >= args.seconds:
            break
    print(json.dumps({"game": args.game, "frames": frames, "seconds": elapsed,
                      "frames_per_s": frames / elapsed}))


if __name__ == "__main__":
    main()
