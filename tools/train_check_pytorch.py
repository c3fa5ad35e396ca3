"""Loads a training run's model into the report's PyTorch `DQN` class (appendix A).

    .venv/bin/python tools/train_check_pytorch.py RUN_DIR [N_ACTIONS]

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)

`load_state_dict(strict=True)` of `model.safetensors` and `best.safetensors` (when present),
then a greedy action on a blank 4x84x84 stack; prints one JSON line, exits 1 on failure.
"""

import json
import os
import sys

import torch
import torch.nn as nn
from safetensors.torch import load_file


class DQN(nn.Module):
    """The report's network, verbatim in structure."""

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
        return self.network(x / 255.0)


def main():
    run = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 4
    out = {}
    for name in ["model.safetensors", "best.safetensors"]:
        path = os.path.join(run, name)
        if not os.path.exists(path):
            continue
        model = DQN(n)
        model.load_state_dict(load_file(path), strict=True)
        with torch.no_grad():
            q = model(torch.zeros(1, 4, 84, 84))
        out[name] = {"q_values": [round(v, 6) for v in q[0].tolist()], "action": int(q.argmax())}
    print(json.dumps(out))
    sys.exit(0 if out else 1)


if __name__ == "__main__":
    main()
