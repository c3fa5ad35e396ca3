"""Stable-Baselines3 on atari-dqn's environments.

``atari_dqn.sb3.make_atari_env(env_id, n_envs, seed=...)`` is, byte for byte,
``VecFrameStack(stable_baselines3.common.env_util.make_atari_env(env_id, n_envs, seed=...), 4)``:
each env is ``gymnasium.make(env_id)`` under SB3's ``Monitor`` and ``AtariWrapper`` (30
no-ops, skip 4 with the max of the last two frames, a lost life ends the episode, FIRE reset,
84x84 grayscale, clipped rewards), stacked four deep on the last axis with zeros before an
episode's first frames, with SB3's same-step autoreset and ``terminal_observation``. It is an
SB3 ``VecEnv``, so ``DQN("CnnPolicy", env)`` and ``PPO("CnnPolicy", env)`` take it unchanged.
The preprocessing runs in Rust on ``num_threads`` threads. Importing this module needs SB3
(``pip install stable-baselines3``); the rest of the package does not.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .vector import Sb3Batch

__all__ = ["AtariVecEnv", "make_atari_env"]

#: What ``get_attr`` answers for every env.
_ATTRIBUTES = {"render_mode": None, "metadata": {"render_modes": ["rgb_array"], "render_fps": 30}}


class AtariVecEnv(VecEnv):
    """SB3's ``VecEnv`` over :class:`atari_dqn.vector.Sb3Batch` (see the module's doc)."""

    def __init__(self, env_id: str, n_envs: int, *, num_threads: int | None = None, **kwargs: Any):
        self._batch = Sb3Batch(env_id, n_envs, num_threads=num_threads, **kwargs)
        super().__init__(
            self._batch.num_envs, self._batch.observation_space, self._batch.action_space
        )

    def reset(self) -> np.ndarray:
        seeds = self._seeds
        first = None
        if any(s is not None for s in seeds):
            if seeds != list(range(seeds[0], seeds[0] + self.num_envs)):
                raise ValueError(
                    f"the envs' seeds are consecutive (env i gets seed + i): got {seeds!r}; "
                    "call seed(s) with one int"
                )
            first = int(seeds[0])
        if any(self._options):
            raise ValueError(f"reset takes no options, got {self._options!r}")
        obs = self._batch.reset(first)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._pending = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        return self._batch.step(self._pending)

    def close(self) -> None:
        self._batch.close()

    def _indices(self, indices: None | int | Sequence[int]) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: None | int | Sequence[int] = None) -> list[Any]:
        if attr_name not in _ATTRIBUTES:
            raise AttributeError(f"the envs have no attribute {attr_name!r} here")
        return [_ATTRIBUTES[attr_name] for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: None | int | Sequence[int] = None) -> None:
        raise AttributeError(f"the envs' attributes cannot be set ({attr_name!r})")

    def env_method(self, method_name: str, *args: Any, indices=None, **kwargs: Any) -> list[Any]:
        if method_name == "get_action_meanings":
            return [self._batch.action_meanings() for _ in self._indices(indices)]
        raise AttributeError(f"the envs have no method {method_name!r} here")

    def env_is_wrapped(self, wrapper_class: type, indices=None) -> list[bool]:
        # SB3's Monitor is part of the stack (its episode statistics are in the infos).
        return [wrapper_class.__name__ == "Monitor" for _ in self._indices(indices)]


def make_atari_env(
    env_id: str,
    n_envs: int = 1,
    seed: int | None = None,
    *,
    n_stack: int = 4,
    num_threads: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
) -> AtariVecEnv:
    """``VecFrameStack(make_atari_env(env_id, n_envs, seed=seed, env_kwargs=env_kwargs),
    n_stack=4)`` of SB3, in Rust (see the module's doc)."""
    if n_stack != 4:
        raise ValueError(f"n_stack must be 4 (SB3's Atari default), got {n_stack}")
    env = AtariVecEnv(env_id, n_envs, num_threads=num_threads, **(env_kwargs or {}))
    if seed is not None:
        env.seed(seed)
    return env
