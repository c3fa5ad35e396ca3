"""The CleanRL dqn_atari.py training loop, timed: the reference of `atari-dqn bench train`.

The loop of cleanrl/dqn_atari.py (epsilon-greedy with linear decay, SB3 ReplayBuffer with
optimize_memory_usage=True, MSE TD loss, Adam, hard target copies), on its environment
(Gymnasium + ale-py BreakoutNoFrameskip-v4 with SB3's NoopReset, MaxAndSkip, EpisodicLife,
FireReset, ClipReward, then Gymnasium's ResizeObservation, Gymnasium 0.29's GrayScaleObservation
(OpenCV's RGB-to-gray: CleanRL pins 0.29.1, and the `cleanrl` preset follows it) and
FrameStackObservation(4)), PyTorch on CPU with 2 threads. It runs `learning_starts` steps
untimed (filling the memory), then times `steps` more steps of full training and prints one
JSON line.

`--pipeline report --loss huber --lr 1.25e-4 --end-e 0.1` is the same loop on the report's
environment instead (ALE/Breakout-v5, which skips 4 frames with sticky actions, then
ResizeObservation, GrayscaleObservation, FrameStackObservation(4) and SB3's MaxAndSkipEnv(4))
with the report's loss and learning rate: the reference of `atari-dqn bench report`.

    .venv/bin/python tools/train_bench_cleanrl.py --learning-starts 5000 --steps 2000

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)
"""

import argparse
import json
import random
import time

import ale_py
import cv2
import gymnasium as gym
import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from stable_baselines3.common.atari_wrappers import (
    ClipRewardEnv,
    EpisodicLifeEnv,
    FireResetEnv,
    MaxAndSkipEnv,
    NoopResetEnv,
)
from stable_baselines3.common.buffers import ReplayBuffer

gym.register_envs(ale_py)


def make_report_env(game, seed):
    def thunk():
        env = gym.make(f"ALE/{game}-v5")
        env = gym.wrappers.RecordEpisodeStatistics(env)
        env = gym.wrappers.ResizeObservation(env, (84, 84))
        env = gym.wrappers.GrayscaleObservation(env)
        env = gym.wrappers.FrameStackObservation(env, 4)
        env = MaxAndSkipEnv(env, skip=4)
        env.action_space.seed(seed)
        return env

    return thunk


def opencv_grayscale(env):
    """Gymnasium 0.29's GrayScaleObservation: `cv2.cvtColor(obs, cv2.COLOR_RGB2GRAY)` (1.x's
    GrayscaleObservation weighs the channels with other coefficients)."""
    space = gym.spaces.Box(0, 255, env.observation_space.shape[:2], np.uint8)
    return gym.wrappers.TransformObservation(
        env, lambda obs: cv2.cvtColor(obs, cv2.COLOR_RGB2GRAY), space
    )


def make_env(env_id, seed):
    def thunk():
        env = gym.make(env_id)
        env = gym.wrappers.RecordEpisodeStatistics(env)
        env = NoopResetEnv(env, noop_max=30)
        env = MaxAndSkipEnv(env, skip=4)
        env = EpisodicLifeEnv(env)
        if "FIRE" in env.unwrapped.get_action_meanings():
            env = FireResetEnv(env)
        env = ClipRewardEnv(env)
        env = gym.wrappers.ResizeObservation(env, (84, 84))
        env = opencv_grayscale(env)
        env = gym.wrappers.FrameStackObservation(env, 4)
        env.action_space.seed(seed)
        return env

    return thunk


class QNetwork(nn.Module):
    def __init__(self, n):
        super().__init__()
        self.network = nn.Sequential(
            nn.Conv2d(4, 32, 8, stride=4), nn.ReLU(),
            nn.Conv2d(32, 64, 4, stride=2), nn.ReLU(),
            nn.Conv2d(64, 64, 3, stride=1), nn.ReLU(),
            nn.Flatten(), nn.Linear(3136, 512), nn.ReLU(),
            nn.Linear(512, n),
        )

    def forward(self, x):
        return self.network(x / 255.0)


def linear_schedule(start_e, end_e, duration, t):
    slope = (end_e - start_e) / duration
    return max(slope * t + start_e, end_e)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--game", default="Breakout")
    p.add_argument("--learning-starts", type=int, default=5000)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--buffer-size", type=int, default=20000)
    p.add_argument("--exploration-steps", type=int, default=5000)
    p.add_argument("--end-e", type=float, default=0.01)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--pipeline", choices=["cleanrl", "report"], default="cleanrl")
    p.add_argument("--loss", choices=["mse", "huber"], default="mse")
    p.add_argument("--lr", type=float, default=1e-4)
    a = p.parse_args()

    torch.set_num_threads(a.threads)
    random.seed(a.seed)
    np.random.seed(a.seed)
    torch.manual_seed(a.seed)
    device = torch.device("cpu")
    if a.pipeline == "report":
        envs = gym.vector.SyncVectorEnv([make_report_env(a.game, a.seed)])
    else:
        envs = gym.vector.SyncVectorEnv([make_env(f"{a.game}NoFrameskip-v4", a.seed)])
    td_loss = F.huber_loss if a.loss == "huber" else F.mse_loss
    q_network = QNetwork(envs.single_action_space.n).to(device)
    optimizer = torch.optim.Adam(q_network.parameters(), lr=a.lr)
    target_network = QNetwork(envs.single_action_space.n).to(device)
    target_network.load_state_dict(q_network.state_dict())
    rb = ReplayBuffer(
        a.buffer_size,
        envs.single_observation_space,
        envs.single_action_space,
        device,
        optimize_memory_usage=True,
        handle_timeout_termination=False,
    )
    obs, _ = envs.reset(seed=a.seed)
    total = a.learning_starts + a.steps
    start = None
    for global_step in range(total):
        if global_step == a.learning_starts:
            start = time.perf_counter()
        epsilon = linear_schedule(1.0, a.end_e, a.exploration_steps, global_step)
        if random.random() < epsilon:
            actions = np.array([envs.single_action_space.sample() for _ in range(envs.num_envs)])
        else:
            q_values = q_network(torch.Tensor(obs).to(device))
            actions = torch.argmax(q_values, dim=1).cpu().numpy()
        next_obs, rewards, terminations, truncations, infos = envs.step(actions)
        real_next_obs = next_obs.copy()
        for idx, trunc in enumerate(truncations):
            if trunc:
                real_next_obs[idx] = infos["final_obs"][idx]
        rb.add(obs, real_next_obs, actions, rewards, terminations, infos)
        obs = next_obs
        if global_step > a.learning_starts:
            if global_step % 4 == 0:
                data = rb.sample(32)
                with torch.no_grad():
                    target_max, _ = target_network(data.next_observations).max(dim=1)
                    td_target = data.rewards.flatten() + 0.99 * target_max * (1 - data.dones.flatten())
                old_val = q_network(data.observations).gather(1, data.actions).squeeze()
                loss = td_loss(td_target, old_val)
                optimizer.zero_grad()
                loss.backward()
                optimizer.step()
            if global_step % 1000 == 0:
                target_network.load_state_dict(q_network.state_dict())
    elapsed = time.perf_counter() - start
    print(json.dumps({
        "steps": a.steps,
        "learning_starts": a.learning_starts,
        "steps_per_s": a.steps / elapsed,
        "torch": torch.__version__,
        "threads": a.threads,
    }))


if __name__ == "__main__":
    main()
