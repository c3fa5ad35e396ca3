"""`atari_dqn.make_vec(wrappers="gymnasium")` against Gymnasium's own stack:
`SyncVectorEnv` of `FrameStackObservation(AtariPreprocessing(gymnasium.make(id, frameskip=1)),
4)` with next-step autoreset, byte for byte, across resets, life losses and truncations."""

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import AtariPreprocessing, FrameStackObservation

import atari_dqn


def reference(env_id, n, **kwargs):
    def one():
        env = gymnasium.make(env_id, frameskip=1, **kwargs)
        return FrameStackObservation(AtariPreprocessing(env), 4)

    return gymnasium.vector.SyncVectorEnv([one] * n, autoreset_mode=AutoresetMode.NEXT_STEP)


def assert_infos_equal(a, b, where):
    assert list(a) == list(b), f"{where}: keys {list(a)} vs {list(b)}"
    for key in a:
        assert a[key].dtype == b[key].dtype, f"{where}: {key} {a[key].dtype} vs {b[key].dtype}"
        if a[key].dtype == object:
            assert list(a[key]) == list(b[key]), f"{where}: {key}"
        else:
            np.testing.assert_array_equal(a[key], b[key], err_msg=f"{where}: {key}")


def assert_same_run(env_id, n=3, steps=400, seed=11, threads=None, **kwargs):
    ours = atari_dqn.make_vec(env_id, n, num_threads=threads, **kwargs)
    theirs = reference(env_id, n, **kwargs)
    assert ours.single_observation_space == theirs.single_observation_space
    assert ours.observation_space == theirs.observation_space
    assert ours.single_action_space == theirs.single_action_space
    assert ours.action_space == theirs.action_space
    assert ours.metadata["autoreset_mode"] == theirs.metadata["autoreset_mode"]
    a, ia = ours.reset(seed=seed)
    b, ib = theirs.reset(seed=seed)
    np.testing.assert_array_equal(a, b)
    assert a.dtype == b.dtype and a.shape == b.shape
    assert_infos_equal(ia, ib, "reset")
    rng = np.random.default_rng(seed)
    ends = 0
    for t in range(steps):
        actions = rng.integers(ours.single_action_space.n, size=n)
        a, ra, ta, ua, ia = ours.step(actions)
        b, rb, tb, ub, ib = theirs.step(actions)
        where = f"{env_id} {kwargs} step {t}"
        np.testing.assert_array_equal(a, b, err_msg=where)
        for x, y in [(ra, rb), (ta, tb), (ua, ub)]:
            assert x.dtype == y.dtype, where
            np.testing.assert_array_equal(x, y, err_msg=where)
        assert_infos_equal(ia, ib, where)
        ends += int(ta.sum() + ua.sum())
    ours.close()
    theirs.close()
    return ends


def test_breakout_through_game_overs_and_autoresets():
    assert assert_same_run("ALE/Breakout-v5", steps=500) >= 3


@pytest.mark.parametrize("threads", [1, 2])
def test_truncations_and_any_thread_count(threads):
    ends = assert_same_run(
        "ALE/Pong-v5", n=4, steps=300, threads=threads, max_num_frames_per_episode=400
    )
    assert ends >= 4


@pytest.mark.parametrize("env_id", ["ALE/MsPacman-v5", "ALE/Seaquest-v5", "PongNoFrameskip-v4"])
def test_other_games_and_ids(env_id):
    assert_same_run(env_id, n=2, steps=200)


def test_call_reaches_each_envs_lives_and_ram():
    ours = atari_dqn.make_vec("ALE/Breakout-v5", 2, seed=4)
    theirs = reference("ALE/Breakout-v5", 2)
    theirs.reset(seed=4)
    rng = np.random.default_rng(1)
    for _ in range(60):
        a = rng.integers(4, size=2)
        ours.step(a)
        theirs.step(a)
    rams = theirs.call("get_wrapper_attr", "ale")
    for got, ale in zip(ours.call("ram"), rams):
        np.testing.assert_array_equal(got, ale.getRAM())
    assert ours.call("lives") == tuple(ale.lives() for ale in rams)
    assert ours.get_attr("lives") == ours.call("lives")
    assert ours.call("get_action_meanings")[0] == ["NOOP", "FIRE", "RIGHT", "LEFT"]
    with pytest.raises(AttributeError, match="call reaches"):
        ours.call("seed")


def test_observations_go_to_one_array_and_copies_are_optional():
    env = atari_dqn.make_vec("ALE/Breakout-v5", 2, copy=False, seed=1)
    first, *_ = env.step(np.array([1, 1]))
    second, *_ = env.step(np.array([0, 0]))
    assert first is second, "copy=False hands out the one preallocated array"
    env = atari_dqn.make_vec("ALE/Breakout-v5", 2, seed=1)
    first, *_ = env.step(np.array([1, 1]))
    second, *_ = env.step(np.array([0, 0]))
    assert first is not second and not np.shares_memory(first, second)


def test_bad_input_is_an_exception_with_what_to_do():
    with pytest.raises(ValueError, match="did you mean"):
        atari_dqn.make_vec("ALE/Breakot-v5", 2)
    with pytest.raises(ValueError, match="num_envs must be 1 to 4096"):
        atari_dqn.make_vec("ALE/Breakout-v5", 0)
    with pytest.raises(ValueError, match="num_envs must be 1 to 4096"):
        atari_dqn.make_vec("ALE/Breakout-v5", 10**9)
    with pytest.raises(TypeError):
        atari_dqn.make_vec("ALE/Breakout-v5", "2")
    with pytest.raises(ValueError, match="num_threads must be 1 to num_envs"):
        atari_dqn.make_vec("ALE/Breakout-v5", 2, num_threads=3)
    with pytest.raises(ValueError, match="wrappers must be"):
        atari_dqn.make_vec("ALE/Breakout-v5", 2, wrappers="envpool")
    with pytest.raises(ValueError, match="atari_dqn.sb3.make_atari_env"):
        atari_dqn.make_vec("ALE/Breakout-v5", 2, wrappers="sb3")
    with pytest.raises(ValueError, match="frameskip=1"):
        atari_dqn.make_vec("ALE/Breakout-v5", 2, frameskip=4)
    with pytest.raises(TypeError, match="unexpected keyword"):
        atari_dqn.make_vec("ALE/Breakout-v5", 2, obs_typ="rgb")
    env = atari_dqn.make_vec("ALE/Breakout-v5", 2)
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.array([0, 0]))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape \\(2,\\)"):
        env.step(np.array([0, 0, 0]))
    with pytest.raises(TypeError, match="integers"):
        env.step(np.array([0.5, 1.0]))
    with pytest.raises(ValueError, match="not in the action space Discrete\\(4\\)"):
        env.step(np.array([0, 4]))
    with pytest.raises(gymnasium.error.Error, match="non-negative"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="consecutive"):
        env.reset(seed=[3, 9])
    env.close()
    with pytest.raises(gymnasium.error.ClosedEnvironmentError):
        env.reset()
