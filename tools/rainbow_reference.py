#!/usr/bin/env python3
"""Runs the reference implementation of Data-Efficient Rainbow beside ours: Kaixhin/Rainbow at
commit 1745b18 (a public PyTorch Rainbow whose README gives DER's arguments), on one game and
seed, evaluated as `atari-dqn eval` evaluates our `der` runs (results/README.md), and writes its
small results into OUT:

    eval.json    {"mean", "std", "min", "max", "episodes", "epsilon"}: the final network's 100 games
    scores.json  the 100 raw scores, the command, the commit and the machine
    train.log    the reference's own output (its progress bar's last state only)

    .venv/bin/python tools/rainbow_reference.py --game road_runner --seed 1 --out OUT
        [--rainbow DIR] [--threads 1]

--rainbow names a checkout of https://github.com/Kaixhin/Rainbow (without it the script clones
one into tools/.cache/Rainbow); it must be at commit 1745b18, which the script checks. Nothing
of that repository is copied here. Its code imports the retired atari-py, so the script puts a
stand-in module `atari_py` first on its path: the same calls on ale-py 0.12.1's
`ALEInterface` (integer actions become `ale_py.Action`, ROM paths come from ale-py's ROMs), and
a `sitecustomize` makes headless OpenCV's `destroyAllWindows` (which the reference calls, having
opened no window) a no-op.

The arguments are the README's data-efficient ones (target-update 2000, T-max 100000,
learn-start 1600, memory 100000, replay-frequency 1, multi-step 20, the data-efficient network
with hidden size 256, learning rate 0.0001), except that it evaluates once, at the end, over 100
games (--evaluation-interval 100000 --evaluation-episodes 100) instead of 10 games every 10,000
steps: the protocol of our results (the final network, noisy layers at their mean weights,
epsilon 0.001, whole games with all lives, at most 108,000 frames, no sticky actions, 0-29
no-ops, no FIRE). Training is the same either way (its evaluations only draw from numpy's
generator, which is also the replay's, so the draws differ but not their distribution).
Needs torch, ale-py 0.12.1, opencv, numpy, tqdm and plotly (the reference imports them):
tools/requirements.txt plus `pip install tqdm==4.67.1 plotly==5.24.1`.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
URL = "https://github.com/Kaixhin/Rainbow"
COMMIT = "1745b18"
DER_ARGS = [
    "--target-update", "2000", "--T-max", "100000", "--learn-start", "1600",
    "--memory-capacity", "100000", "--replay-frequency", "1", "--multi-step", "20",
    "--architecture", "data-efficient", "--hidden-size", "256", "--learning-rate", "0.0001",
]
PROTOCOL_ARGS = ["--evaluation-interval", "100000", "--evaluation-episodes", "100"]
EPSILON = 0.001  # Kaixhin's act_e_greedy default, the evaluation's epsilon

# The stand-in for atari-py over ale-py 0.12.1: only what Kaixhin/Rainbow's env.py calls.
STAND_IN = '''
import ale_py
from ale_py import roms as _roms

def list_games():
    return sorted(_roms.get_all_rom_ids())

def get_game_path(game):
    return str(_roms.get_rom_path(game))

class ALEInterface:
    def __init__(self):
        self._ale = ale_py.ALEInterface()
        self._ale.setLoggerMode(ale_py.LoggerMode.Error)

    def setInt(self, key, value):
        self._ale.setInt(key, int(value))

    def setFloat(self, key, value):
        self._ale.setFloat(key, float(value))

    def setBool(self, key, value):
        self._ale.setBool(key, bool(value))

    def loadROM(self, path):
        self._ale.loadROM(path)

    def getMinimalActionSet(self):
        return [a.value for a in self._ale.getMinimalActionSet()]

    def act(self, action):
        return self._ale.act(ale_py.Action(int(action)))

    def game_over(self):
        return self._ale.game_over()

    def reset_game(self):
        self._ale.reset_game()

    def lives(self):
        return self._ale.lives()

    def getScreenGrayscale(self):
        return self._ale.getScreenGrayscale()

    def getScreenRGB(self):
        return self._ale.getScreenRGB()
'''


# OpenCV's headless build (tools/requirements.txt) has no windows, and its destroyAllWindows
# raises; the reference calls it when an env closes, having opened none.
SITE_CUSTOMIZE = '''
import cv2
cv2.destroyAllWindows = lambda: None
'''


def clean_log(text):
    """The reference's output without tqdm's progress bar (redrawn with carriage returns at every
    step: megabytes), keeping its last state and every other line."""
    lines, bar = [], None
    for line in text.replace("\r", "\n").split("\n"):
        # A redraw of the bar, perhaps with the reference's own output after it.
        drawn = re.match(r"(.*?(?:it/s|s/it)\])(.*)", line)
        if drawn:
            bar, line = drawn.group(1), drawn.group(2)
        if line.strip():
            lines.append(line)
    return "\n".join(lines + ([bar] if bar else [])) + "\n"


def cpu_model():
    """The CPU's model name, with its family and model numbers (a VM's name may be only the
    vendor's), and the logical CPUs."""
    fields = {}
    with open("/proc/cpuinfo") as f:
        for line in f:
            key, _, value = line.partition(":")
            fields.setdefault(key.strip(), value.strip())
    name = fields.get("model name", "unknown")
    family, model = fields.get("cpu family"), fields.get("model")
    numbers = f" (family {family} model {model})" if family and model else ""
    return f"{name}{numbers}, {os.cpu_count()} logical CPUs"


def checkout(path):
    if path is None:
        path = os.path.join(HERE, ".cache", "Rainbow")
        if not os.path.isdir(path):
            subprocess.run(["git", "clone", "--quiet", URL, path], check=True)
        subprocess.run(["git", "-C", path, "checkout", "--quiet", COMMIT], check=True)
    head = subprocess.run(["git", "-C", path, "rev-parse", "HEAD"], check=True,
                          capture_output=True, text=True).stdout.strip()
    if not head.startswith(COMMIT):
        sys.exit(f"error: {path} is at {head}, not {COMMIT}; run `git -C {path} checkout {COMMIT}`")
    return os.path.abspath(path), head


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--game", default="road_runner", help="ALE ROM id (road_runner, freeway, ...)")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--out", required=True, help="folder for eval.json, scores.json, train.log")
    p.add_argument("--rainbow", help=f"a checkout of {URL} at {COMMIT}")
    p.add_argument("--threads", type=int, default=1, help="torch's threads")
    args = p.parse_args()
    import ale_py  # noqa: F401  (checked here, so that a missing package fails before the run)
    import torch
    if ale_py.__version__ != "0.12.1":
        sys.exit(f"error: ale-py {ale_py.__version__} is installed; the reference runs on 0.12.1")
    repo, head = checkout(args.rainbow)
    os.makedirs(args.out, exist_ok=True)
    run_id = f"{args.game}-seed{args.seed}"
    with tempfile.TemporaryDirectory() as work:
        with open(os.path.join(work, "atari_py.py"), "w") as f:
            f.write(STAND_IN)
        with open(os.path.join(work, "sitecustomize.py"), "w") as f:
            f.write(SITE_CUSTOMIZE)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([work, repo]),
                   OMP_NUM_THREADS=str(args.threads), MKL_NUM_THREADS=str(args.threads))
        cmd = [sys.executable, os.path.join(repo, "main.py"), "--id", run_id, "--seed",
               str(args.seed), "--game", args.game, "--disable-cuda", *DER_ARGS, *PROTOCOL_ARGS]
        start = time.time()
        with open(os.path.join(args.out, "train.log"), "w") as log:
            subprocess.run(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT,
                           check=True)
        seconds = time.time() - start
        log_path = os.path.join(args.out, "train.log")
        with open(log_path) as f:
            text = clean_log(f.read())
        with open(log_path, "w") as f:
            f.write(text)
        metrics = torch.load(os.path.join(work, "results", run_id, "metrics.pth"),
                             weights_only=False)
    if metrics["steps"] != [100000]:
        sys.exit(f"error: the reference evaluated at steps {metrics['steps']}, not once at 100000")
    scores = [float(s) for s in metrics["rewards"][-1]]
    record = {"mean": statistics.fmean(scores), "std": statistics.pstdev(scores),
              "min": min(scores), "max": max(scores), "episodes": len(scores), "epsilon": EPSILON}
    with open(os.path.join(args.out, "eval.json"), "w") as f:
        f.write(json.dumps(record) + "\n")
    with open(os.path.join(args.out, "scores.json"), "w") as f:
        json.dump({"reference": f"{URL} @ {head}", "command": ["main.py", *cmd[2:]],
                   "game": args.game,
                   "seed": args.seed, "threads": args.threads, "torch": torch.__version__,
                   "ale_py": ale_py.__version__, "cpu": cpu_model(), "seconds": round(seconds),
                   "scores": scores}, f, indent=1)
        f.write("\n")
    print(json.dumps(record))


if __name__ == "__main__":
    main()
