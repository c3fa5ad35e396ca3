"""Trained agents from Python: ``atari_dqn.load(run_dir_or_model)`` acts as ``atari-dqn eval``
acts, on the observations of the preset the network was trained on."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _atari_dqn


class Agent:
    """A Q-network of atari-dqn's engine: ``q_values(observations)`` and
    ``act(observations, epsilon=0.0)``, whose ε-greedy decisions are drawn as
    ``atari-dqn eval --seed`` draws them (from the agent's ``seed``)."""

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        #: One observation's shape (stack, height, width), uint8.
        self.obs_shape: tuple[int, ...] = tuple(inner.obs_shape)
        self.num_actions = len(inner.action_meanings())

    def get_action_meanings(self) -> list[str]:
        return list(self._inner.action_meanings())

    def _batch(self, observations: Any) -> tuple[bytes, bool]:
        obs = np.asarray(observations)
        if obs.dtype != np.uint8:
            raise TypeError(f"observations are uint8 image stacks, got {obs.dtype}")
        single = obs.shape == self.obs_shape
        if not single and obs.shape[1:] != self.obs_shape:
            raise ValueError(
                f"observations must have the shape {self.obs_shape} or (n, *{self.obs_shape}), "
                f"got {obs.shape}"
            )
        return np.ascontiguousarray(obs).tobytes(), single

    def q_values(self, observations: Any) -> np.ndarray:
        """The Q-values, float32, ``(n, actions)`` (``(actions,)`` for one observation)."""
        data, single = self._batch(observations)
        q = np.frombuffer(self._inner.q_values(data), dtype="<f4").reshape(-1, self.num_actions)
        return q[0] if single else q

    def act(self, observations: Any, epsilon: float = 0.0) -> np.ndarray | int:
        """One action per observation (an int for one observation): the greedy one, or with
        probability ``epsilon`` a uniform random one."""
        data, single = self._batch(observations)
        actions = np.asarray(self._inner.act(data, float(epsilon)), dtype=np.int64)
        return int(actions[0]) if single else actions

    def save(self, path: str) -> None:
        """The network as safetensors, under PyTorch ``state_dict`` names (atomically)."""
        self._inner.save(str(path))


def load(path: str, *, game: str | None = None, preset: str | None = None, seed: int = 0) -> Agent:
    """The agent of a run directory (its best model) or of a model file (then ``game`` and
    ``preset`` say what it plays and on which preprocessing); ``seed`` seeds its ε decisions."""
    return Agent(_atari_dqn.Agent.load(str(path), game, preset, seed))


def untrained(game: str, *, preset: str | None = None, seed: int = 0) -> Agent:
    """A network of ``preset`` on ``game`` initialised as a run starts it (a baseline)."""
    return Agent(_atari_dqn.Agent.untrained(game, preset, seed))
