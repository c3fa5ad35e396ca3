#!/usr/bin/env python3
"""`atari-dqn emulate` against ale-py 0.12.1 on fresh random action sequences, game by game.

For each game it draws a new random sequence of full-action-set ids (each held for 1-24
frames, so paddles and joysticks travel), runs `atari-dqn emulate` and tools/ale_emulate.py on
it, and compares the two outputs line by line (RAM, screen MD5, reward, lives, game over and
the resets after each game over). The seed is printed, so that a failure can be replayed.

    .venv/bin/python tools/emulate_check.py --bin target/release/atari-dqn [--frames 3000] [--seed S] [GAME ...]

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)

With no games it checks all 104 that ALE registers. Exits 1 if any game differs.
"""
import argparse
import pathlib
import random
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from ale_traces import all_games  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bin", required=True)
    p.add_argument("--frames", type=int, default=3000)
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("games", nargs="*")
    args = p.parse_args()
    seed = args.seed if args.seed is not None else int(time.time())
    print(f"seed {seed}", flush=True)
    games = args.games or all_games()
    here = pathlib.Path(__file__).parent
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for i, game in enumerate(games):
            rng = random.Random(seed * 1000 + i)
            actions = []
            while len(actions) < args.frames:
                actions += [rng.randrange(18)] * rng.randint(1, 24)
            (tmp / "actions").write_text("\n".join(map(str, actions[: args.frames])) + "\n")
            ours, theirs = tmp / "ours", tmp / "theirs"
            subprocess.run([args.bin, "emulate", "--game", game, "--actions", tmp / "actions",
                            "--out", ours], check=True, stderr=subprocess.DEVNULL)
            subprocess.run([sys.executable, here / "ale_emulate.py", "--game", game, "--actions",
                            tmp / "actions", "--out", theirs], check=True,
                           stderr=subprocess.DEVNULL)
            a, b = ours.read_text().splitlines(), theirs.read_text().splitlines()
            diff = next((k for k, (x, y) in enumerate(zip(a, b)) if x != y), None)
            if diff is None and len(a) != len(b):
                diff = min(len(a), len(b))
            if diff is None:
                print(f"{game}: {len(a)} lines identical", flush=True)
            else:
                failed.append(game)
                print(f"{game}: line {diff} differs:\n  ours {a[diff][:200] if diff < len(a) else '(end)'}"
                      f"\n  ALE  {b[diff][:200] if diff < len(b) else '(end)'}", flush=True)
    print(f"{len(games) - len(failed)} of {len(games)} games identical"
          + (f"; differ: {', '.join(failed)}" if failed else ""))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
