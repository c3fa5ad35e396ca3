"""EnvPool's asynchronous interface on atari-dqn's environments: ``make_pool(id, num_envs,
batch_size=...)`` steps each environment on Rust threads as soon as its action is sent, and
``recv()`` returns the first ``batch_size`` that finished, while the others keep running.

    pool = atari_dqn.make_pool("ALE/Breakout-v5", num_envs=16, batch_size=8, seed=0)
    pool.async_reset()
    while True:
        obs, rewards, terminations, truncations, info = pool.recv()
        env_id = info["env_id"]
        pool.send(policy(obs), env_id)

Every environment is Gymnasium's ``FrameStackObservation(AtariPreprocessing(env), 4)`` with
Gymnasium 1.x's next-step autoreset, as in ``make_vec``: given the same actions, each env's
observations, rewards and flags are ``make_vec``'s, whatever order the results arrive in.
With ``batch_size == num_envs``, ``step(actions)`` and ``reset()`` are the synchronous calls.
"""

from __future__ import annotations

import os
from typing import Any, Optional

import numpy as np
from gymnasium import error, spaces

from . import _atari_dqn
from .env import _setting_text
from .registry import resolve
from .vector import _BASE_KEYS, _MAX_SEED, _Outputs


class AtariPool:
    """``num_envs`` environments of one game stepped asynchronously (EnvPool's ``send``/
    ``recv``); results come ``batch_size`` at a time, with ``info["env_id"]`` naming whose."""

    def __init__(
        self,
        game: str,
        settings: dict[str, str],
        num_envs: int,
        *,
        batch_size: Optional[int] = None,
        num_threads: Optional[int] = None,
        copy: bool = True,
    ) -> None:
        for name, value in [("num_envs", num_envs), ("batch_size", batch_size),
                            ("num_threads", num_threads)]:
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer))):
                raise TypeError(f"{name} must be an int, got {value!r}")
        num_envs = int(num_envs)
        batch_size = num_envs if batch_size is None else int(batch_size)
        if num_threads is None:
            num_threads = max(1, min(num_envs, os.cpu_count() or 1))
        if min(num_envs, batch_size, int(num_threads)) < 0:
            raise ValueError(
                f"num_envs, batch_size and num_threads must be positive, got {num_envs}, "
                f"{batch_size}, {num_threads}"
            )
        self._pool = _atari_dqn.Pool(game, settings, num_envs, batch_size, int(num_threads))
        self.num_envs = num_envs
        self.batch_size = batch_size
        self.num_threads = int(num_threads)
        self.copy = copy
        shape = tuple(self._pool.obs_shape)
        self.single_observation_space = spaces.Box(0, 255, shape, np.uint8)
        self.single_action_space = spaces.Discrete(self._pool.num_actions)
        self.observation_space = self.single_observation_space
        self.action_space = self.single_action_space
        self.all_env_ids = np.arange(num_envs, dtype=np.int32)
        self._o = _Outputs(self._pool, batch_size, shape, num_envs, own="env_id")
        self._ids_buffer = bytearray(8 * num_envs)
        self._ids = np.frombuffer(self._ids_buffer, dtype=np.int64)
        # Envs whose reset was sent: a step before it is refused here, as Gymnasium refuses it.
        self._reset_sent = np.zeros(num_envs, dtype=np.bool_)
        self.closed = False

    def _check_open(self) -> None:
        if self.closed:
            raise error.ClosedEnvironmentError("the pool is closed; make a new one")

    def _env_ids(self, env_id: Any) -> int:
        """Copies ``env_id`` (all envs when None) into the id buffer; returns how many."""
        ids = self.all_env_ids if env_id is None else np.asarray(env_id)
        if ids.ndim != 1 or not np.issubdtype(ids.dtype, np.integer):
            raise TypeError(f"env_id must be a 1-d array of env indices, got {env_id!r}")
        if not 0 < len(ids) <= self.num_envs:
            raise ValueError(f"env_id names 1 to {self.num_envs} envs, got {len(ids)}")
        self._ids[: len(ids)] = ids
        return len(ids)

    def async_reset(self, seed: Optional[int] = None, env_id: Any = None) -> None:
        """Sends a reset to every env (or those of ``env_id``), env ``i`` seeded with
        ``seed + i`` when seeded; ``recv`` returns their first observations."""
        self._check_open()
        if seed is not None and (
            isinstance(seed, bool)
            or not isinstance(seed, (int, np.integer))
            or not 0 <= seed <= _MAX_SEED - (self.num_envs - 1)
        ):
            raise ValueError(
                f"seed {seed!r} must be a non-negative int below 2**64 - num_envs "
                "(env i is seeded with seed + i)"
            )
        n = self._env_ids(env_id)
        self._pool.send_reset(self._ids_buffer, n, None if seed is None else int(seed))
        self._reset_sent[self._ids[:n]] = True

    def send(self, action: Any, env_id: Any = None) -> None:
        """Sends each env of ``env_id`` (all envs when None) its action; the envs start at once.
        An env whose last result was not received yet cannot be sent another action."""
        self._check_open()
        n = self._env_ids(env_id)
        a = np.asarray(action)
        if a.shape != (n,):
            raise ValueError(f"action must have the shape ({n},), one per env of env_id, got {a.shape}")
        if not np.issubdtype(a.dtype, np.integer):
            raise TypeError(f"actions must be integers in {self.single_action_space}, got {a.dtype}")
        ids = self._ids[:n]
        inside = ids[(ids >= 0) & (ids < self.num_envs)]
        never = inside[~self._reset_sent[inside]]
        if never.size:
            raise error.ResetNeeded(
                f"envs {never.tolist()} were never reset: call async_reset (or reset) first"
            )
        self._o.actions[:n] = a
        self._pool.send(self._o.actions_buffer, self._ids_buffer, n)

    def recv(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Waits for the first ``batch_size`` results and returns them (obs, rewards,
        terminations, truncations, info) in the order they finished; ``info["env_id"]``
        names whose they are."""
        self._check_open()
        if self._pool.pending < self.batch_size:
            raise ValueError(
                f"recv returns batch_size ({self.batch_size}) results, but "
                f"{self._pool.pending} env(s) have a reset or step in flight, so it would wait "
                "forever; send to more envs first"
            )
        self._pool.recv(self.batch_size)
        o = self._o
        obs = o.obs.copy() if self.copy else o.obs
        info = {
            "env_id": o.env_id.copy(),
            "lives": o.lives.copy(),
            "episode_frame_number": o.episode_frame_number.copy(),
            "frame_number": o.frame_number.copy(),
        }
        return obs, o.rewards.copy(), o.terminated.copy(), o.truncated.copy(), info

    def step(self, action: Any, env_id: Any = None):
        """``send(action, env_id)`` then ``recv()``."""
        self.send(action, env_id)
        return self.recv()

    def reset(self, seed: Optional[int] = None, env_id: Any = None) -> tuple[np.ndarray, dict[str, Any]]:
        """``async_reset(seed, env_id)`` then ``recv()``'s observations and info (with
        ``batch_size == num_envs``, all envs' first observations)."""
        self.async_reset(seed, env_id)
        obs, _, _, _, info = self.recv()
        return obs, info

    @property
    def pending(self) -> int:
        """Envs sent a reset or an action whose result was not received yet."""
        return 0 if self.closed else self._pool.pending

    def get_action_meanings(self) -> list[str]:
        self._check_open()
        return list(self._pool.action_meanings())

    def lives(self, i: int) -> int:
        """Env ``i``'s lives now (not while it has a step in flight)."""
        self._check_open()
        return self._pool.lives(int(i))

    def ram(self, i: int) -> np.ndarray:
        """Env ``i``'s console RAM now (not while it has a step in flight)."""
        self._check_open()
        return np.frombuffer(self._pool.ram(int(i)), dtype=np.uint8)

    def close(self) -> None:
        """Stops the worker threads (after the steps in flight) and frees the envs."""
        if not self.closed:
            self.closed = True
            self._pool = None


def make_pool(
    id: str,
    num_envs: int,
    *,
    batch_size: Optional[int] = None,
    num_threads: Optional[int] = None,
    copy: bool = True,
    **kwargs: Any,
) -> AtariPool:
    """An :class:`AtariPool` of ``num_envs`` environments of ``id`` (an id ale-py registers),
    each Gymnasium's Atari stack, whose results ``recv`` returns ``batch_size`` (default:
    ``num_envs``) at a time; ``num_threads`` defaults to the cores (at most one per env)."""
    _, spec = resolve(id)
    unknown = set(kwargs) - _BASE_KEYS
    if unknown:
        raise TypeError(f"make_pool() got unexpected keyword arguments {sorted(unknown)}")
    values = {**spec, **kwargs}
    values.pop("game")
    values["frameskip"] = kwargs.get("frameskip", 1)
    if values["frameskip"] != 1:
        raise ValueError(
            "AtariPreprocessing skips frames itself: the base env needs frameskip=1, got "
            f"{values['frameskip']!r}"
        )
    settings = {k: _setting_text(k, v) for k, v in values.items()}
    return AtariPool(id, settings, num_envs, batch_size=batch_size, num_threads=num_threads, copy=copy)
