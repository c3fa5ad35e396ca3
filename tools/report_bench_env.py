"""The report's environment micro-benchmark (section 7.1), timed: the reference of
`atari-dqn bench report`.

Random actions through the report's pipeline with every wrapper on: ALE/<Game>-v5 (which
skips 4 frames with sticky actions), ResizeObservation((84, 84)), GrayscaleObservation,
FrameStackObservation(4), then SB3's MaxAndSkipEnv(4); a reset whenever an episode ends.
Prints one JSON line. Versions: ale-py 0.12.1, gymnasium 1.x, stable-baselines3 2.x.

    .venv/bin/python tools/report_bench_env.py --steps 10000

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)
"""

import argparse
import json
import time

import ale_py
import gymnasium as gym
from stable_baselines3.common.atari_wrappers import MaxAndSkipEnv

gym.register_envs(ale_py)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--game", default="Breakout")
    p.add_argument("--steps", type=int, default=10000)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()

    env = gym.make(f"ALE/{a.game}-v5")
    env = gym.wrappers.ResizeObservation(env, (84, 84))
    env = gym.wrappers.GrayscaleObservation(env)
    env = gym.wrappers.FrameStackObservation(env, 4)
    env = MaxAndSkipEnv(env, skip=4)
    env.action_space.seed(a.seed)
    env.reset(seed=a.seed)
    start = time.perf_counter()
    for _ in range(a.steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    print(json.dumps({
        "steps": a.steps,
        "steps_per_s": a.steps / elapsed,
        "ale_py": ale_py.__version__,
        "gymnasium": gym.__version__,
    }))


if __name__ == "__main__":
    main()
