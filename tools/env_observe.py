#!/usr/bin/env python3
"""The reference for `atari-dqn observe`: the same protocol, run by Gymnasium + ale-py.

    .venv/bin/python tools/env_observe.py --game breakout --actions FILE --out FILE
    .venv/bin/python tools/env_observe.py --rom PATH --actions FILE --out FILE

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)

The environment is
    AtariPreprocessing(gym.make("ALE/<Game>-v5", frameskip=1, repeat_action_probability=0.0),
                       noop_max=0, frame_skip=4, screen_size=84,
                       terminal_on_life_loss=False, grayscale_obs=True)
first reset with seed=0. FILE holds one action per line, an index into the game's minimal
action set (blank lines are skipped). Output, one JSON line each:
    {"reset": true, "obs": "<md5>"}                                   per reset (the first too)
    {"s": index, "a": action, "r": reward, "t": terminated, "obs": "<md5>"}   per step
where obs is the MD5 of the 84x84 observation bytes and r the summed raw reward (a float).
A terminated or truncated step is followed by an unseeded reset.
"""
import argparse
import hashlib
import json
import sys

import ale_py
import gymnasium as gym
from ale_py import roms
from gymnasium.wrappers import AtariPreprocessing

PINNED_ALE_PY = "0.12.1"


def make_env(game):
    gym.register_envs(ale_py)
    name = game.title().replace("_", "")
    base = gym.make(f"ALE/{name}-v5", frameskip=1, repeat_action_probability=0.0)
    return AtariPreprocessing(base, noop_max=0, frame_skip=4, screen_size=84,
                              terminal_on_life_loss=False, grayscale_obs=True)


def md5(obs):
    return hashlib.md5(obs.tobytes()).hexdigest()


def parse_actions(text, count):
    actions = []
    for n, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line:
            continue
        if not line.isdigit():
            raise ValueError(f"line {n}: '{line}' is not an action index (a non-negative integer)")
        a = int(line)
        if a >= count:
            raise ValueError(f"line {n}: action {a} is out of range: this game has {count} actions")
        actions.append(a)
    return actions


def run(env, actions, out):
    obs, _ = env.reset(seed=0)
    out.write(json.dumps({"reset": True, "obs": md5(obs)}) + "\n")
    for s, a in enumerate(actions):
        obs, r, terminated, truncated, _ = env.step(a)
        out.write(json.dumps({"s": s, "a": a, "r": r, "t": terminated, "obs": md5(obs)}) + "\n")
        if terminated or truncated:
            obs, _ = env.reset()
            out.write(json.dumps({"reset": True, "obs": md5(obs)}) + "\n")


def game_of_rom(path):
    """The ROM id of an ALE-supported ROM file, by MD5 (ale-py loads ROMs by id)."""
    digest = hashlib.md5(open(path, "rb").read()).hexdigest()
    for rom_id in roms.get_all_rom_ids():
        if hashlib.md5(open(roms.get_rom_path(rom_id), "rb").read()).hexdigest() == digest:
            return rom_id
    sys.exit(f"{path} is not a ROM ale-py {ale_py.__version__} supports (MD5 {digest})")


def main():
    if ale_py.__version__ != PINNED_ALE_PY:
        sys.exit(f"need ale-py {PINNED_ALE_PY}, found {ale_py.__version__}")
    p = argparse.ArgumentParser()
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--game")
    g.add_argument("--rom")
    p.add_argument("--actions", required=True)
    p.add_argument("--out", required=True)
    args = p.parse_args()
    env = make_env(args.game or game_of_rom(args.rom))
    try:
        text = open(args.actions).read()
    except OSError as e:
        sys.exit(f"cannot read the actions file {args.actions}: {e}")
    try:
        actions = parse_actions(text, env.action_space.n)
    except ValueError as e:
        sys.exit(f"{args.actions}: {e}")
    with open(args.out, "w") as out:
        run(env, actions, out)


if __name__ == "__main__":
    main()
