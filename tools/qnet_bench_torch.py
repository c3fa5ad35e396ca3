#!/usr/bin/env python3
"""PyTorch reference for `atari-dqn bench learner`: the same work as `qnet::bench::learner`.

One DQN update = target forward on the next observations [32, 4, 84, 84] u8 (no grad), online
forward on the observations, Huber loss on Q(s, a), backward, Adam step (lr 1e-4). One action =
batch-1 forward from a u8 numpy frame and argmax. Both run with torch.set_num_threads(THREADS)
(default 2) and print one JSON line: {"updates_per_s": .., "act_per_s": ..}.

Usage: .venv/bin/python tools/qnet_bench_torch.py [--threads 2] [--seconds 10]

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)
"""

import argparse
import json
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

assert torch.__version__.startswith("2.9."), f"reference figures were taken with torch 2.9, not {torch.__version__}"

BATCH = 32
ACTIONS = 4
DISTINCT_OBS = 64


class QNetwork(nn.Module):
    """The report's model."""

    def __init__(self, nb_actions):
        super().__init__()
        self.network = nn.Sequential(
            nn.Conv2d(4, 32, 8, stride=4), nn.ReLU(),
            nn.Conv2d(32, 64, 4, stride=2), nn.ReLU(),
            nn.Conv2d(64, 64, 3, stride=1), nn.ReLU(),
            nn.Flatten(), nn.Linear(3136, 512), nn.ReLU(),
            nn.Linear(512, nb_actions),
        )

    def forward(self, x):
        return self.network(x / 255.)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(1)
    rng = np.random.default_rng(2)

    q = QNetwork(ACTIONS)
    target = QNetwork(ACTIONS)
    target.load_state_dict(q.state_dict())
    opt = torch.optim.Adam(q.parameters(), lr=1e-4)

    obs = torch.from_numpy(rng.integers(0, 256, (BATCH, 4, 84, 84), dtype=np.uint8))
    next_obs = torch.from_numpy(rng.integers(0, 256, (BATCH, 4, 84, 84), dtype=np.uint8))
    actions = torch.arange(BATCH) % ACTIONS
    rewards = (torch.arange(BATCH) % 3).float() - 1.0
    dones = (torch.arange(BATCH) % 7 == 0).float()
    frames = rng.integers(0, 256, (DISTINCT_OBS, 4, 84, 84), dtype=np.uint8)
    gamma = 0.99

    def update():
        with torch.no_grad():
            target_max, _ = target(next_obs).max(dim=1)
            td_target = rewards + gamma * (1 - dones) * target_max
        old_val = q(obs).gather(1, actions.unsqueeze(1)).squeeze(1)
        loss = F.smooth_l1_loss(old_val, td_target)
        opt.zero_grad()
        loss.backward()
        opt.step()

    def act(i):
        with torch.no_grad():
            x = torch.from_numpy(frames[i % DISTINCT_OBS][None])
            return int(q(x).argmax(dim=1).item())

    budget = max(args.seconds / 2, 0.05)
    for _ in range(3):
        update()
    start = time.perf_counter()
    n = 0
    while time.perf_counter() - start < budget:
        update()
        n += 1
    updates_per_s = n / (time.perf_counter() - start)

    for i in range(20):
        act(i)
    start = time.perf_counter()
    n = 0
    while time.perf_counter() - start < budget:
        for _ in range(16):
            act(n)
            n += 1
    act_per_s = n / (time.perf_counter() - start)
    print(json.dumps({"updates_per_s": round(updates_per_s, 2), "act_per_s": round(act_per_s, 1)}))


if __name__ == "__main__":
    main()
