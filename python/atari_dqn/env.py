"""ale-py's ``AtariEnv`` on atari-dqn's emulator: the same observations, rewards, flags, info
and spaces, seeded as ale-py seeds (``reset(seed=...)``), for every id ale-py registers."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import error, spaces

from . import _atari_dqn

#: ale-py's keyword arguments that atari-dqn takes, with how each becomes the text the Rust
#: side reads (``AtariConfig::set``).
_SETTINGS = (
    "mode",
    "difficulty",
    "obs_type",
    "frameskip",
    "repeat_action_probability",
    "full_action_space",
    "max_num_frames_per_episode",
)


def _setting_text(key: str, value: Any) -> str:
    if key == "frameskip":
        if isinstance(value, tuple):
            # ale-py's (low, high): a count drawn with np_random.integers(low, high).
            if len(value) != 2 or not all(isinstance(v, int) for v in value):
                raise error.Error(
                    f"Invalid stochastic frameskip {value!r}: expected a tuple (low, high) of "
                    "two integers."
                )
            if value[0] >= value[1]:
                raise error.Error(
                    "Invalid stochastic frameskip, lower bound must be strictly less than upper "
                    f"bound, got {value!r}."
                )
            if value[0] <= 0:
                raise error.Error(
                    f"Invalid stochastic frameskip, lower bound must be positive, got {value!r}."
                )
            return f"{value[0]}..{value[1]}"
        if isinstance(value, bool) or not isinstance(value, int):
            raise error.Error(f"Invalid frameskip type: {type(value)}, expected an int or a tuple.")
        if value <= 0:
            raise error.Error(f"Invalid frameskip {value}: it must be positive.")
        return str(value)
    if key == "full_action_space":
        if not isinstance(value, bool):
            raise TypeError(f"full_action_space must be a bool, got {value!r}")
        return "true" if value else "false"
    if key == "repeat_action_probability":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"repeat_action_probability must be a number, got {value!r}")
        return repr(float(value))
    if key == "obs_type":
        if value not in ("rgb", "grayscale", "ram"):
            raise error.Error(
                f"Invalid observation type: {value}. Expecting: rgb, grayscale, ram."
            )
        return value
    # mode, difficulty, max_num_frames_per_episode: an int or None.
    if value is None:
        return "none"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise TypeError(f"{key} must be a non-negative int or None, got {value!r}")
    return str(int(value))


class AtariEnv(gymnasium.Env):
    """``ale_py.env.AtariEnv`` with atari-dqn's emulator behind it.

    Takes ale-py's keyword arguments (``game``, ``mode``, ``difficulty``, ``obs_type``,
    ``frameskip``, ``repeat_action_probability``, ``full_action_space``,
    ``max_num_frames_per_episode``, ``render_mode``). ``continuous`` and ``sound_obs`` are not
    supported, and ``render_mode="human"`` neither (watch an agent with ``atari-dqn eval
    --window``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        game: str = "pong",
        mode: int | None = None,
        difficulty: int | None = None,
        obs_type: str = "rgb",
        frameskip: tuple[int, int] | int = 4,
        repeat_action_probability: float = 0.25,
        full_action_space: bool = False,
        continuous: bool = False,
        max_num_frames_per_episode: int | None = None,
        render_mode: str | None = None,
        sound_obs: bool = False,
    ) -> None:
        if continuous:
            raise error.Error("continuous actions are not supported by atari_dqn (ale-py has them)")
        if sound_obs:
            raise error.Error("sound observations are not supported by atari_dqn (ale-py has them)")
        if render_mode is not None and render_mode != "rgb_array":
            raise error.Error(
                f"Render mode {render_mode} not supported (rgb_array); atari-dqn eval --window "
                "shows a game"
            )
        values = {
            "mode": mode,
            "difficulty": difficulty,
            "obs_type": obs_type,
            "frameskip": frameskip,
            "repeat_action_probability": repeat_action_probability,
            "full_action_space": full_action_space,
            "max_num_frames_per_episode": max_num_frames_per_episode,
        }
        settings = {k: _setting_text(k, v) for k, v in values.items()}
        self._env = _atari_dqn.Env(game, settings)
        self.render_mode = render_mode
        self._obs_type = obs_type
        self._shape = tuple(self._env.obs_shape)
        self.action_space = spaces.Discrete(len(self._env.action_meanings()))
        self.observation_space = spaces.Box(low=0, high=255, shape=self._shape, dtype=np.uint8)
        self._closed = False

    def _obs(self, data: bytearray) -> np.ndarray:
        return np.frombuffer(data, dtype=np.uint8).reshape(self._shape)

    @staticmethod
    def _info(numbers: tuple[int, int, int]) -> dict[str, Any]:
        lives, episode_frame_number, frame_number = numbers
        return {
            "lives": lives,
            "episode_frame_number": episode_frame_number,
            "frame_number": frame_number,
        }

    def _check_open(self) -> None:
        if self._closed:
            raise error.ClosedEnvironmentError("the environment is closed; make a new one")

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self._check_open()
        # Gymnasium's own checks of the seed (a non-negative int), as ale-py's reset runs them.
        super().reset(seed=seed, options=options)
        if seed is not None and seed >= 2**64:
            raise error.Error(f"seed {seed} is larger than atari_dqn takes (below 2**64)")
        data, numbers, seeds = self._env.reset(seed)
        info = self._info(numbers)
        if seeds is not None:
            info["seeds"] = (np.uint32(seeds[0]), np.uint32(seeds[1]))
        return self._obs(data), info

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self._check_open()
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
            raise TypeError(f"an action is an int in {self.action_space}, got {action!r}")
        if not 0 <= int(action) < self.action_space.n:
            raise ValueError(
                f"action {action} is not in the action space {self.action_space}; give 0 to "
                f"{self.action_space.n - 1}"
            )
        try:
            data, reward, terminated, truncated, numbers = self._env.step(int(action))
        except RuntimeError as e:
            if "reset" in str(e):
                raise error.ResetNeeded(str(e)) from e
            raise
        return self._obs(data), reward, terminated, truncated, self._info(numbers)

    def render(self) -> np.ndarray | None:
        self._check_open()
        if self.render_mode == "rgb_array":
            return np.frombuffer(self._env.render(), dtype=np.uint8).reshape(210, 160, 3)
        return None

    def get_action_meanings(self) -> list[str]:
        return list(self._env.action_meanings())

    def ram(self) -> np.ndarray:
        """The console's 128 bytes of RAM (ale-py's ``ale.getRAM()``)."""
        self._check_open()
        return np.frombuffer(self._env.ram(), dtype=np.uint8)

    def close(self) -> None:
        self._closed = True
