"""Vector environments whose preprocessing runs in Rust, byte-exact with their Python
references: ``wrappers="gymnasium"`` is Gymnasium's ``AtariPreprocessing`` +
``FrameStackObservation(4)`` in a ``SyncVectorEnv``, with Gymnasium 1.x's next-step autoreset;
``wrappers="cleanrl"`` is CleanRL's ``dqn_atari.py`` env with the same-step autoreset and infos
of the Gymnasium 0.29.1 it pins."""

from __future__ import annotations

import os
import time
from typing import Any, Sequence

import gymnasium
import numpy as np
from gymnasium import error, spaces
from gymnasium.vector import AutoresetMode

from . import _atari_dqn
from .env import _setting_text
from .registry import resolve

#: The largest seed the environments take (seeds are 64-bit on the Rust side).
_MAX_SEED = 2**64 - 1


class _Outputs:
    """numpy views of the output buffers a Rust vector env or pool writes (made once), in the
    order of its ``outputs()``: ``rows`` places each (one per env, or one per result a pool's
    ``recv`` returns). Their owner's own output is ``terminal`` for a vector env (same-step
    autoreset's terminal observations; empty under next-step autoreset) and ``env_id`` for a
    pool. ``actions`` views the buffer the ``num_actions`` actions are handed over in."""

    def __init__(
        self, source: Any, rows: int, shape: tuple[int, ...], num_actions: int, own: str
    ) -> None:
        b = self._buffers = source.outputs()
        self.obs = np.frombuffer(b[0], dtype=np.uint8).reshape(rows, *shape)
        self.rewards = np.frombuffer(b[1], dtype=np.float64)
        self.terminated = np.frombuffer(b[2], dtype=np.bool_)
        self.truncated = np.frombuffer(b[3], dtype=np.bool_)
        self.lives = np.frombuffer(b[4], dtype=np.int64)
        self.episode_frame_number = np.frombuffer(b[5], dtype=np.int64)
        self.frame_number = np.frombuffer(b[6], dtype=np.int64)
        if own == "terminal":
            terminal = np.frombuffer(b[7], dtype=np.uint8)
            self.terminal = terminal.reshape(rows, *shape) if terminal.size else terminal
        else:
            self.env_id = np.frombuffer(b[7], dtype=np.int32)
        self.episode_return = np.frombuffer(b[8], dtype=np.float64)
        self.episode_length = np.frombuffer(b[9], dtype=np.int64)
        self.episode_ended = np.frombuffer(b[10], dtype=np.bool_)
        self.actions_buffer = bytearray(8 * num_actions)
        self.actions = np.frombuffer(self.actions_buffer, dtype=np.int64)


class AtariVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of one game under one wrapper stack, stepped on Rust threads.

    The observations are written into one preallocated array; ``copy=True`` (the default,
    as ``SyncVectorEnv``'s) returns a copy of it at each step, ``copy=False`` the array
    itself, which the next step overwrites.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        game: str,
        settings: dict[str, str],
        num_envs: int,
        *,
        wrappers: str = "gymnasium",
        num_threads: int | None = None,
        copy: bool = True,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs must be an int, got {num_envs!r}")
        if num_threads is None:
            num_threads = max(1, min(int(num_envs), os.cpu_count() or 1))
        elif isinstance(num_threads, bool) or not isinstance(num_threads, (int, np.integer)):
            raise TypeError(f"num_threads must be an int or None, got {num_threads!r}")
        if int(num_envs) < 0 or int(num_threads) < 0:
            raise ValueError(f"num_envs and num_threads must be positive, got {num_envs}, {num_threads}")
        self._venv = _atari_dqn.VectorEnv(game, settings, wrappers, int(num_envs), int(num_threads))
        self.num_envs = int(num_envs)
        self.num_threads = int(num_threads)
        self.copy = copy
        shape = tuple(self._venv.obs_shape)
        n = self.num_envs
        self.single_observation_space = spaces.Box(0, 255, shape, np.uint8)
        self.observation_space = spaces.Box(0, 255, (n, *shape), np.uint8)
        self.single_action_space = spaces.Discrete(self._venv.num_actions)
        self.action_space = spaces.MultiDiscrete(np.full(n, self._venv.num_actions))
        self.render_mode = None
        self._o = _Outputs(self._venv, n, shape, n, own="terminal")
        self._started = False
        self.closed = False

    def _check_open(self) -> None:
        if self.closed:
            raise error.ClosedEnvironmentError("the vector env is closed; make a new one")

    def _infos(self, seeds: Sequence[int] | None = None) -> dict[str, Any]:
        # As SyncVectorEnv's `_add_info` gathers the envs' info dicts: an array per key and
        # a mask `_key` of the envs that reported it (all of them here).
        every = np.ones(self.num_envs, dtype=np.bool_)
        infos: dict[str, Any] = {
            "lives": self._o.lives.copy(),
            "_lives": every.copy(),
            "episode_frame_number": self._o.episode_frame_number.copy(),
            "_episode_frame_number": every.copy(),
            "frame_number": self._o.frame_number.copy(),
            "_frame_number": every.copy(),
        }
        if seeds is not None:
            column = np.full(self.num_envs, None, dtype=object)
            for i, s in enumerate(seeds):
                a, b = _atari_dqn.seeds_of(s)
                column[i] = (np.uint32(a), np.uint32(b))
            # After the numbers, as ale-py's reset info has them.
            infos["seeds"] = column
            infos["_seeds"] = every.copy()
        return infos

    def _out(self, array: np.ndarray) -> np.ndarray:
        return array.copy() if self.copy else array

    def reset(
        self,
        *,
        seed: int | Sequence[int] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self._check_open()
        if options:
            raise ValueError(f"reset takes no options, got {options!r}")
        first = None
        seeds = None
        if seed is not None:
            if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
                first = int(seed)
            else:
                seed = [int(s) for s in seed]
                if len(seed) != self.num_envs or seed != list(range(seed[0], seed[0] + self.num_envs)):
                    raise ValueError(
                        "seeds for the environments are consecutive, one each (env i gets "
                        f"seed + i): give one int, got {seed!r}"
                    )
                first = seed[0]
            if not 0 <= first <= _MAX_SEED - (self.num_envs - 1):
                raise error.Error(
                    f"seed {first} must be a non-negative int below 2**64 - num_envs "
                    "(env i is seeded with seed + i)"
                )
            seeds = range(first, first + self.num_envs)
        self._venv.reset(first)
        self._started = True
        return self._out(self._o.obs), self._infos(seeds)

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        self._check_open()
        if not self._started:
            raise error.ResetNeeded("call reset before step")
        a = np.asarray(actions)
        if a.shape != (self.num_envs,):
            raise ValueError(
                f"actions must have the shape ({self.num_envs},), one per env, got {a.shape}"
            )
        if not np.issubdtype(a.dtype, np.integer):
            raise TypeError(f"actions must be integers in {self.single_action_space}, got {a.dtype}")
        self._o.actions[:] = a
        self._venv.step(self._o.actions_buffer)
        return (
            self._out(self._o.obs),
            self._o.rewards.copy(),
            self._o.terminated.copy(),
            self._o.truncated.copy(),
            self._infos(),
        )

    #: What ``call`` and ``get_attr`` reach in each env, and how.
    _PER_ENV = {
        "lives": lambda self, i: self._venv.lives(i),
        "ram": lambda self, i: np.frombuffer(self._venv.ram(i), dtype=np.uint8),
        "get_action_meanings": lambda self, i: list(self._venv.action_meanings()),
    }

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Each env's ``lives``, ``ram`` (its console RAM now) or ``get_action_meanings``,
        as ``SyncVectorEnv.call`` gathers them (a tuple, env by env)."""
        self._check_open()
        if name not in self._PER_ENV or args or kwargs:
            raise AttributeError(
                f"call reaches {sorted(self._PER_ENV)} of each env (without arguments), not "
                f"{name!r}"
            )
        return tuple(self._PER_ENV[name](self, i) for i in range(self.num_envs))

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """``call(name)``: the same per-env state."""
        return self.call(name)

    def close_extras(self, **kwargs: Any) -> None:
        self.closed = True


class CleanRlVectorEnv(AtariVectorEnv):
    """CleanRL's env: ``SyncVectorEnv([make_env(env_id, seed + i, ...) ...])`` of its
    ``dqn_atari.py`` (SB3's NoopReset(30), MaxAndSkip(4), EpisodicLife, FireReset, ClipReward,
    then Gymnasium's ResizeObservation((84, 84)), grayscale and a stack of 4), with the
    same-step autoreset and the ``infos`` of the Gymnasium 0.29.1 that CleanRL pins: at an
    episode's end ``final_observation`` and ``final_info`` (object arrays, None for the other
    envs, with ``_final_observation`` / ``_final_info`` masks), the info of a whole game's end
    holding RecordEpisodeStatistics' ``episode`` (``r``, ``l``, ``t``). The other ``infos``
    arrays are each env's step numbers (lives, frame numbers); for an env that was reset
    in the step, Gymnasium 0.29.1 gives its reset's info there instead."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # RecordEpisodeStatistics' clock, for the episode's "t".
        self._episode_start = np.full(self.num_envs, time.perf_counter())

    def reset(self, *, seed: Any = None, options: Any = None) -> tuple[np.ndarray, dict[str, Any]]:
        out = super().reset(seed=seed, options=options)
        self._episode_start[:] = time.perf_counter()
        return out

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        obs, rewards, terminations, truncations, infos = super().step(actions)
        done = terminations | truncations
        if done.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            final_info = np.full(self.num_envs, None, dtype=object)
            now = time.perf_counter()
            for i in np.flatnonzero(done):
                final_obs[i] = self._o.terminal[i].copy()
                info: dict[str, Any] = {
                    "lives": int(self._o.lives[i]),
                    "episode_frame_number": int(self._o.episode_frame_number[i]),
                    "frame_number": int(self._o.frame_number[i]),
                }
                if self._o.episode_ended[i]:
                    info["episode"] = {
                        "r": np.array([self._o.episode_return[i]]),
                        "l": np.array([self._o.episode_length[i]], dtype=np.int32),
                        "t": np.array([round(now - self._episode_start[i], 6)]),
                    }
                    self._episode_start[i] = now
                final_info[i] = info
            infos["final_observation"] = final_obs
            infos["_final_observation"] = done.copy()
            infos["final_info"] = final_info
            infos["_final_info"] = done.copy()
        return obs, rewards, terminations, truncations, infos


def make_vec(
    id: str,
    num_envs: int,
    *,
    wrappers: str = "gymnasium",
    num_threads: int | None = None,
    seed: int | None = None,
    copy: bool = True,
    **kwargs: Any,
) -> AtariVectorEnv:
    """A vector env of ``num_envs`` environments of ``id`` (an id ale-py registers) under a
    wrapper stack that runs in Rust.

    ``wrappers="gymnasium"``: byte-exact with ``SyncVectorEnv`` of
    ``FrameStackObservation(AtariPreprocessing(gymnasium.make(id, frameskip=1, **kwargs)), 4)``
    (AtariPreprocessing's defaults: 30 no-ops, frame skip 4 with the max of the last two
    frames, grayscale 84x84), with Gymnasium 1.x's next-step autoreset. ``frameskip`` is 1
    unless given (AtariPreprocessing skips frames itself). ``num_threads`` defaults to the
    cores (at most one per env); ``seed`` seeds the first reset (env i with seed + i).

    ``wrappers="cleanrl"``: CleanRL's ``dqn_atari.py`` env (:class:`CleanRlVectorEnv`), on the
    id's own base env (``gymnasium.make(id)``, as CleanRL makes it), so that its script runs
    on it with only the env's construction swapped.
    """
    _, spec = resolve(id)
    unknown = set(kwargs) - _BASE_KEYS
    if unknown:
        raise TypeError(f"make_vec() got unexpected keyword arguments {sorted(unknown)}")
    if wrappers not in ("gymnasium", "cleanrl"):
        raise ValueError(
            f"wrappers must be \"gymnasium\" or \"cleanrl\" for a Gymnasium vector env, got "
            f"{wrappers!r}; SB3's stack (make_atari_env + VecFrameStack) is "
            "atari_dqn.sb3.make_atari_env, an SB3 VecEnv, or atari_dqn.vector.Sb3Batch without SB3"
        )
    values = {**spec, **kwargs}
    values.pop("game")
    if wrappers == "gymnasium":
        values["frameskip"] = kwargs.get("frameskip", 1)
        if values["frameskip"] != 1:
            raise ValueError(
                "AtariPreprocessing skips frames itself: the base env needs frameskip=1, got "
                f"{values['frameskip']!r}"
            )
    settings = {k: _setting_text(k, v) for k, v in values.items()}
    kind = CleanRlVectorEnv if wrappers == "cleanrl" else AtariVectorEnv
    env = kind(id, settings, num_envs, wrappers=wrappers, num_threads=num_threads, copy=copy)
    if seed is not None:
        env.reset(seed=seed)
    return env


class Sb3Batch:
    """SB3's ``VecFrameStack(make_atari_env(env_id, n_envs), 4)`` as SB3's ``VecEnv`` steps it
    (``reset()`` -> obs; ``step(actions)`` -> obs, rewards, dones, infos), without SB3
    itself: :class:`atari_dqn.sb3.AtariVecEnv` is this batch under SB3's ``VecEnv`` class."""

    def __init__(self, env_id: str, n_envs: int, *, num_threads: int | None = None, **kwargs: Any):
        if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)):
            raise TypeError(f"n_envs must be an int, got {n_envs!r}")
        _, spec = resolve(env_id)
        spec.pop("game")
        unknown = set(kwargs) - _BASE_KEYS
        if unknown:
            raise TypeError(f"unexpected keyword arguments for the env {sorted(unknown)}")
        settings = {k: _setting_text(k, v) for k, v in {**spec, **kwargs}.items()}
        if num_threads is None:
            num_threads = max(1, min(int(n_envs), os.cpu_count() or 1))
        self._venv = _atari_dqn.VectorEnv(env_id, settings, "sb3", int(n_envs), int(num_threads))
        n = self.num_envs = int(n_envs)
        shape = tuple(self._venv.obs_shape)
        self.observation_space = spaces.Box(0, 255, shape, np.uint8)
        self.action_space = spaces.Discrete(self._venv.num_actions)
        self._o = _Outputs(self._venv, n, shape, n, own="terminal")
        self._started = False
        # Monitor's clock, for its "t" (seconds since the env was made).
        self._t_start = time.time()

    def action_meanings(self) -> list[str]:
        return list(self._venv.action_meanings())

    def reset(self, seed: int | None = None) -> np.ndarray:
        if seed is not None and not 0 <= seed <= _MAX_SEED - (self.num_envs - 1):
            raise ValueError(f"seed {seed} must be a non-negative int below 2**64 - n_envs")
        self._venv.reset(seed)
        self._started = True
        return self._o.obs.copy()

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if not self._started:
            raise error.ResetNeeded("call reset() before step()")
        a = np.asarray(actions)
        if a.size == self.num_envs:
            a = a.reshape(self.num_envs)
        if a.shape != (self.num_envs,) or not np.issubdtype(a.dtype, np.integer):
            raise ValueError(
                f"actions must be {self.num_envs} integers in {self.action_space}, got {a!r}"
            )
        self._o.actions[:] = a
        self._venv.step(self._o.actions_buffer)
        dones = self._o.terminated | self._o.truncated
        infos = []
        for i in range(self.num_envs):
            # The keys in the order SB3's envs give them: the ALE's, Monitor's at a game's
            # end, then DummyVecEnv's.
            info: dict[str, Any] = {
                "lives": int(self._o.lives[i]),
                "episode_frame_number": int(self._o.episode_frame_number[i]),
                "frame_number": int(self._o.frame_number[i]),
            }
            if self._o.episode_ended[i]:
                info["episode"] = {
                    "r": round(float(self._o.episode_return[i]), 6),
                    "l": int(self._o.episode_length[i]),
                    "t": round(time.time() - self._t_start, 6),
                }
            info["TimeLimit.truncated"] = bool(self._o.truncated[i] and not self._o.terminated[i])
            if dones[i]:
                info["terminal_observation"] = self._o.terminal[i].copy()
            infos.append(info)
        return self._o.obs.copy(), self._o.rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self._started = False


#: The base env's keyword arguments a vector env takes.
_BASE_KEYS = {
    "mode",
    "difficulty",
    "repeat_action_probability",
    "full_action_space",
    "max_num_frames_per_episode",
    "frameskip",
}
