"""Agents from Python: `atari_dqn.untrained`, `.save`, `atari_dqn.load`, their Q-values and
ε-greedy actions, and bad input."""

import numpy as np
import pytest

import atari_dqn


@pytest.fixture(scope="module")
def observations():
    env = atari_dqn.make_vec("ALE/Breakout-v5", 3, seed=2)
    rng = np.random.default_rng(0)
    for _ in range(40):
        obs, *_ = env.step(rng.integers(4, size=3))
    return obs


def test_q_values_and_greedy_actions_agree_and_survive_a_save(observations, tmp_path):
    agent = atari_dqn.untrained("breakout", preset="cleanrl", seed=7)
    assert agent.obs_shape == (4, 84, 84) and agent.num_actions == 4
    assert agent.get_action_meanings() == ["NOOP", "FIRE", "RIGHT", "LEFT"]
    q = agent.q_values(observations)
    assert q.dtype == np.float32 and q.shape == (3, 4) and np.isfinite(q).all()
    np.testing.assert_array_equal(agent.act(observations), q.argmax(axis=1))
    assert agent.act(observations[0]) == int(q[0].argmax())
    np.testing.assert_array_equal(agent.q_values(observations[1]), q[1])
    path = tmp_path / "model.safetensors"
    agent.save(path)
    again = atari_dqn.load(path, game="breakout", preset="cleanrl")
    np.testing.assert_array_equal(again.q_values(observations), q)
    other = atari_dqn.untrained("breakout", preset="cleanrl", seed=8)
    assert not np.array_equal(other.q_values(observations), q), "the seed decides the weights"


def test_epsilon_decisions_follow_the_seed(observations):
    batch = np.repeat(observations, 100, axis=0)
    a = atari_dqn.untrained("breakout", preset="cleanrl", seed=1).act(batch, epsilon=1.0)
    b = atari_dqn.untrained("breakout", preset="cleanrl", seed=1).act(batch, epsilon=1.0)
    c = atari_dqn.untrained("breakout", preset="cleanrl", seed=2).act(batch, epsilon=1.0)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert set(a.tolist()) == {0, 1, 2, 3}, "uniform over the four actions"


def test_bad_input_is_an_exception_with_what_to_do(observations, tmp_path):
    agent = atari_dqn.untrained("breakout", preset="cleanrl")
    with pytest.raises(TypeError, match="uint8"):
        agent.q_values(observations.astype(np.float32))
    with pytest.raises(ValueError, match="shape"):
        agent.act(observations[:, :2])
    with pytest.raises(ValueError, match="epsilon"):
        agent.act(observations, epsilon=2.0)
    with pytest.raises(ValueError, match="did you mean"):
        atari_dqn.untrained("breakot")
    with pytest.raises(ValueError):
        atari_dqn.untrained("breakout", preset="no-such-preset")
    model = tmp_path / "m.safetensors"
    agent.save(model)
    with pytest.raises(ValueError, match="give the game"):
        atari_dqn.load(model)
    # A network for Breakout's 4 actions does not play Pong's 6.
    with pytest.raises(RuntimeError, match="4 outputs .* but pong has 6 actions"):
        atari_dqn.load(model, game="pong", preset="cleanrl")
    garbage = tmp_path / "garbage.safetensors"
    garbage.write_bytes(b"not a model" * 10)
    with pytest.raises(RuntimeError, match="not a valid safetensors file"):
        atari_dqn.load(garbage, game="breakout", preset="cleanrl")
    with pytest.raises(RuntimeError, match="cannot read it"):
        atari_dqn.load(tmp_path / "missing.safetensors", game="breakout")
