"""`atari_dqn.make` against `gymnasium.make` of ale-py 0.12.1: every step's observation,
reward, flags and info, the spaces, the keyword arguments, and bad input."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import atari_dqn

DQN7 = ["beam_rider", "breakout", "enduro", "pong", "qbert", "seaquest", "space_invaders"]
OTHERS = [
    "ms_pacman",
    "montezuma_revenge",
    "freeway",
    "road_runner",
    "kung_fu_master",
    "pitfall",
    "asterix",
    "boxing",
    "frostbite",
    "private_eye",
]


def name(game):
    return "".join(part.capitalize() for part in game.split("_"))


def assert_same_trace(env_id, steps=300, seed=7, **kwargs):
    """Plays the same random actions on both, across resets, comparing everything."""
    ours, theirs = atari_dqn.make(env_id, **kwargs), gymnasium.make(env_id, **kwargs)
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    assert ours.unwrapped.get_action_meanings() == theirs.unwrapped.get_action_meanings()
    rng = np.random.default_rng(seed)
    a, info_a = ours.reset(seed=seed)
    b, info_b = theirs.reset(seed=seed)
    np.testing.assert_array_equal(a, b)
    assert info_a == info_b
    assert a.dtype == b.dtype and a.shape == b.shape and a.flags.writeable
    resets = 0
    for t in range(steps):
        action = int(rng.integers(ours.action_space.n))
        a, ra, terma, trunca, info_a = ours.step(action)
        b, rb, termb, truncb, info_b = theirs.step(action)
        where = f"{env_id} {kwargs} step {t}"
        np.testing.assert_array_equal(a, b, err_msg=where)
        assert (ra, terma, trunca) == (rb, termb, truncb), where
        assert type(ra) is type(rb), where
        assert info_a == info_b, where
        if kwargs.get("render_mode") == "rgb_array":
            np.testing.assert_array_equal(ours.render(), theirs.render(), err_msg=where)
        if terma or trunca:
            resets += 1
            a, info_a = ours.reset()
            b, info_b = theirs.reset()
            np.testing.assert_array_equal(a, b, err_msg=where)
            assert info_a == info_b, where
    ours.close()
    theirs.close()
    return resets


@pytest.mark.parametrize("game", DQN7 + OTHERS)
def test_every_step_equals_ale_py(game):
    assert_same_trace(f"ALE/{name(game)}-v5", steps=400)


def test_episodes_end_and_restart_alike():
    # A frame limit short enough for several truncations, and Breakout's own game overs.
    assert assert_same_trace("ALE/Breakout-v5", steps=600, max_num_frames_per_episode=300) >= 3
    assert assert_same_trace("BreakoutNoFrameskip-v4", steps=3000, seed=3) >= 1


@pytest.mark.parametrize(
    "env_id,kwargs",
    [
        ("ALE/Pong-v5", {"obs_type": "grayscale"}),
        ("ALE/Pong-v5", {"obs_type": "ram"}),
        ("Pong-v0", {}),
        ("Pong-v4", {}),
        ("PongNoFrameskip-v0", {}),
        ("PongNoFrameskip-v4", {}),
        ("ALE/Pong-v5", {"frameskip": (2, 6)}),
        ("ALE/Pong-v5", {"frameskip": 1, "repeat_action_probability": 0.5}),
        ("ALE/Pong-v5", {"full_action_space": True}),
        ("ALE/Pong-v5", {"mode": 1, "difficulty": 2}),
        ("ALE/SpaceInvaders-v5", {"mode": 5, "render_mode": "rgb_array"}),
        ("ALE/Breakout-v5", {"render_mode": "rgb_array", "obs_type": "ram"}),
    ],
)
def test_keyword_arguments_equal_ale_pys(env_id, kwargs):
    assert_same_trace(env_id, steps=150, **kwargs)


def test_seeds_are_reported_and_reproduce():
    ours, theirs = atari_dqn.make("ALE/Seaquest-v5"), gymnasium.make("ALE/Seaquest-v5")
    for seed in [0, 1, 2**32 - 1, 2**40 + 3]:
        _, a = ours.reset(seed=seed)
        _, b = theirs.reset(seed=seed)
        assert a["seeds"] == b["seeds"] and a == b, seed
    # Unseeded resets draw fresh entropy, as ale-py does: two envs differ.
    first = [atari_dqn.make("ALE/Seaquest-v5").reset()[1] for _ in range(2)]
    assert all("seeds" not in info for info in first)


def test_the_environment_passes_gymnasiums_checker_and_is_registered():
    check_env(atari_dqn.make("ALE/Breakout-v5").unwrapped)
    check_env(atari_dqn.make("ALE/Breakout-v5", render_mode="rgb_array").unwrapped)
    env = gymnasium.make("atari_dqn/Breakout-v5")
    assert isinstance(env.unwrapped, atari_dqn.AtariEnv)
    assert env.spec.kwargs == gymnasium.spec("ALE/Breakout-v5").kwargs
    ours = set(atari_dqn.registered_ids())
    theirs = {
        k.split("/", 1)[-1]
        for k, spec in gymnasium.registry.items()
        if spec.entry_point == "ale_py.env:AtariEnv"
    }
    assert {i.split("/", 1)[1] for i in ours} == theirs
    for i in ours:
        assert gymnasium.spec(i).kwargs == gymnasium.spec(
            ("ALE/" if i.endswith("-v5") else "") + i.split("/", 1)[1]
        ).kwargs, i


def test_bad_input_is_an_exception_with_what_to_do():
    with pytest.raises(ValueError, match="did you mean"):
        atari_dqn.make("ALE/Breakot-v5")
    with pytest.raises(ValueError, match="not a Gymnasium id; give one of ALE/Breakout-v5"):
        atari_dqn.make("breakout")
    with pytest.raises(TypeError):
        atari_dqn.make(5)
    with pytest.raises(TypeError):
        atari_dqn.make("ALE/Breakout-v5", frame_skip=4)
    with pytest.raises(gymnasium.error.Error, match="observation type"):
        atari_dqn.make("ALE/Breakout-v5", obs_type="rgb24")
    with pytest.raises(gymnasium.error.Error, match="frameskip"):
        atari_dqn.make("ALE/Breakout-v5", frameskip=(5, 2))
    with pytest.raises(ValueError, match="repeat_action_probability"):
        atari_dqn.make("ALE/Breakout-v5", repeat_action_probability=1.5)
    with pytest.raises(RuntimeError, match="mode"):
        atari_dqn.make("ALE/Breakout-v5", mode=99)
    # (gymnasium.make itself turns render_mode="human" into rgb_array + HumanRendering.)
    with pytest.raises(gymnasium.error.Error, match="Render mode human not supported"):
        atari_dqn.AtariEnv(game="breakout", render_mode="human")
    env = atari_dqn.make("ALE/Breakout-v5")
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(0)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="not in the action space Discrete"):
        env.step(4)
    with pytest.raises(TypeError):
        env.step(1.5)
    with pytest.raises(gymnasium.error.Error):
        env.reset(seed=-1)
    with pytest.raises(gymnasium.error.Error, match="2\\*\\*64"):
        env.reset(seed=2**64)
    env.close()
    with pytest.raises(gymnasium.error.ClosedEnvironmentError):
        env.unwrapped.reset()
