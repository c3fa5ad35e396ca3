"""SB3's Atari stack: `atari_dqn`'s against `VecFrameStack(make_atari_env(id, 3, seed), 4)` of
SB3 2.9.2, recorded by tools/sb3_fixture.py (every step's observations, rewards, dones and
infos), and live where SB3 is installed, with SB3's DQN and PPO training on it."""

import json
import pathlib
import zlib

import numpy as np
import pytest

from atari_dqn.vector import Sb3Batch

FIXTURES = sorted((pathlib.Path(__file__).parent / "fixtures").glob("sb3_*.json"))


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
            out[k] = v
    return out


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.stem)
def test_every_step_equals_sb3s_recorded_one(path):
    f = json.loads(path.read_text())
    env = Sb3Batch(f["env_id"], f["n_envs"])
    assert list(env.observation_space.shape) == f["obs_shape"][1:]
    obs = env.reset(seed=f["seed"])
    assert str(obs.dtype) == f["obs_dtype"] and list(obs.shape) == f["obs_shape"]
    assert crc(obs) == f["reset_obs"]
    ends = 0
    for t, (actions, want) in enumerate(zip(f["actions"], f["steps"])):
        obs, rewards, dones, infos = env.step(np.array(actions))
        where = f"{f['env_id']} step {t}"
        assert str(rewards.dtype) == f["rewards_dtype"], where
        assert rewards.tolist() == want["rewards"] and dones.tolist() == want["dones"], where
        got = [plain(i) for i in infos]
        if "infos" in want:
            assert got == want["infos"], where
            ends += 1
        assert zlib.crc32(json.dumps(got, sort_keys=True).encode()) == want["infos_crc32"], where
        assert crc(obs) == want["obs"], where
    assert ends >= 1


def test_the_terminal_observation_is_the_last_stack():
    env = Sb3Batch("BreakoutNoFrameskip-v4", 1)
    obs = env.reset(seed=3)
    assert (obs[0, :, :, :3] == 0).all(), "zeros before the first frame"
    previous = obs
    for _ in range(2000):
        obs, _, dones, infos = env.step(np.array([1]))
        if dones[0]:
            terminal = infos[0]["terminal_observation"]
            np.testing.assert_array_equal(terminal[..., :3], previous[0, ..., 1:])
            assert (obs[0, ..., :3] == 0).all(), "the new episode's stack starts from zeros"
            return
        previous = obs
    pytest.fail("no episode ended")


def test_bad_input_is_an_exception():
    with pytest.raises(TypeError):
        Sb3Batch("BreakoutNoFrameskip-v4", "3")
    with pytest.raises(TypeError, match="unexpected keyword"):
        Sb3Batch("BreakoutNoFrameskip-v4", 2, frame_skip=4)
    env = Sb3Batch("BreakoutNoFrameskip-v4", 2)
    import gymnasium

    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.array([0, 0]))
    env.reset()
    with pytest.raises(ValueError, match="2 integers"):
        env.step(np.array([0.5, 0.5]))
    with pytest.raises(ValueError, match="not in the action space"):
        env.step(np.array([0, 9]))


def needs_sb3():
    pytest.importorskip(
        "stable_baselines3",
        reason="SB3 (and torch) not installed: the live comparison and the training runs are "
        "skipped; the recorded comparison ran",
    )


def test_live_against_sb3_and_its_vec_env_api():
    needs_sb3()
    from stable_baselines3.common.env_util import make_atari_env as sb3_make_atari_env
    from stable_baselines3.common.vec_env import VecEnv, VecFrameStack

    import atari_dqn.sb3

    ours = atari_dqn.sb3.make_atari_env("ALE/Breakout-v5", n_envs=2, seed=5)
    theirs = VecFrameStack(sb3_make_atari_env("ALE/Breakout-v5", n_envs=2, seed=5), 4)
    assert isinstance(ours, VecEnv)
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    np.testing.assert_array_equal(ours.reset(), theirs.reset())
    rng = np.random.default_rng(0)
    for t in range(300):
        a = rng.integers(4, size=2)
        o1, r1, d1, i1 = ours.step(a)
        o2, r2, d2, i2 = theirs.step(a)
        np.testing.assert_array_equal(o1, o2, err_msg=f"step {t}")
        assert r1.dtype == r2.dtype and (r1 == r2).all() and (d1 == d2).all(), t
        assert [plain(i) for i in i1] == [plain(i) for i in i2], t
    assert ours.env_method("get_action_meanings") == theirs.env_method("get_action_meanings")


def test_sb3s_dqn_and_ppo_train_on_it():
    needs_sb3()
    from stable_baselines3 import DQN, PPO

    import atari_dqn.sb3

    env = atari_dqn.sb3.make_atari_env("BreakoutNoFrameskip-v4", n_envs=4, seed=0)
    PPO("CnnPolicy", env, n_steps=64, batch_size=64, n_epochs=1, verbose=0).learn(512)
    env = atari_dqn.sb3.make_atari_env("BreakoutNoFrameskip-v4", n_envs=1, seed=0)
    model = DQN("CnnPolicy", env, buffer_size=2000, learning_starts=500, verbose=0)
    model.learn(2000)
    assert model.num_timesteps >= 2000
