"""Records SB3's Atari vector env for the Python package's tests: for each game,
`VecFrameStack(make_atari_env(id, n_envs=3, seed=SEED), 4)` stepped with seeded random
actions, every step's CRC-32 of the observations, the rewards, dones, and the CRC-32 of the
infos as sorted JSON (Monitor's wall-clock "t" left out, `terminal_observation` as its
CRC-32 and shape), with the infos themselves at the steps where an env is done.

    .venv/bin/python tools/sb3_fixture.py        # writes python/tests/fixtures/sb3_<game>.json

Needs the references of tools/requirements.txt (stable-baselines3 2.9.2, ale-py 0.12.1,
Gymnasium 1.4.0). python/tests/test_sb3.py replays the actions on atari_dqn's and compares.
"""

import json
import pathlib
import zlib

import ale_py
import gymnasium
import numpy as np
import stable_baselines3
from stable_baselines3.common.env_util import make_atari_env
from stable_baselines3.common.vec_env import VecFrameStack

GAMES = {"BreakoutNoFrameskip-v4": 1200, "ALE/Pong-v5": 400, "MsPacmanNoFrameskip-v4": 600}
N_ENVS, SEED = 3, 42
OUT = pathlib.Path(__file__).resolve().parent.parent / "python" / "tests" / "fixtures"


def crc(a):
    return zlib.crc32(np.ascontiguousarray(a).tobytes())


def plain(info):
    out = {}
    for k, v in info.items():
        if k == "terminal_observation":
            out[k] = {"crc32": crc(v), "shape": list(v.shape)}
        elif k == "episode":
            out[k] = {"r": v["r"], "l": v["l"]}
        else:
            out[k] = v.item() if hasattr(v, "item") else v
    return out


def record(env_id, steps):
    env = VecFrameStack(make_atari_env(env_id, n_envs=N_ENVS, seed=SEED), 4)
    obs = env.reset()
    rng = np.random.default_rng(SEED)
    actions = rng.integers(env.action_space.n, size=(steps, N_ENVS))
    rows = []
    for a in actions:
        obs2, rewards, dones, infos = env.step(a)
        plain_infos = [plain(i) for i in infos]
        row = {
            "obs": crc(obs2),
            "rewards": rewards.tolist(),
            "dones": dones.tolist(),
            "infos_crc32": zlib.crc32(json.dumps(plain_infos, sort_keys=True).encode()),
        }
        if dones.any():
            row["infos"] = plain_infos
        rows.append(row)
    return {
        "env_id": env_id,
        "n_envs": N_ENVS,
        "seed": SEED,
        "versions": {
            "stable-baselines3": stable_baselines3.__version__,
            "ale-py": ale_py.__version__,
            "gymnasium": gymnasium.__version__,
        },
        "reset_obs": crc(obs),
        "obs_shape": list(obs.shape),
        "obs_dtype": str(obs.dtype),
        "rewards_dtype": str(rewards.dtype),
        "actions": actions.tolist(),
        "steps": rows,
    }


def main():
    assert stable_baselines3.__version__ == "2.9.2" and ale_py.__version__ == "0.12.1"
    OUT.mkdir(parents=True, exist_ok=True)
    for env_id, steps in GAMES.items():
        name = env_id.split("/")[-1].split("-")[0].replace("NoFrameskip", "").lower()
        path = OUT / f"sb3_{name}.json"
        path.write_text(json.dumps(record(env_id, steps)) + "\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
