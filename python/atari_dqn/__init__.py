"""atari-dqn from Python: Atari 2600 environments on atari-dqn's emulator, equal to ale-py's.

``atari_dqn.make(id, **kwargs)`` is ``gymnasium.make(id, **kwargs)`` of ale-py 0.12.1 for every
id ale-py registers (``ALE/Breakout-v5``, ``Breakout-v0``, ``Breakout-v4``,
``BreakoutNoFrameskip-v4``, ...) and its keyword arguments, with the same observations,
rewards, flags, info and spaces. The ids are also registered in Gymnasium under this
package's namespace: ``gymnasium.make("atari_dqn/Breakout-v5")``. ROMs are installed on first
use, as the command line does (``atari_dqn.roms.install()`` installs them all).
"""

from __future__ import annotations

from typing import Any

import gymnasium

from . import _atari_dqn, roms
from .env import AtariEnv

__all__ = ["AtariEnv", "make", "registered_ids", "roms", "ALE_PY_VERSION"]

#: The ale-py release whose environments these equal.
ALE_PY_VERSION: str = _atari_dqn.ALE_PY_VERSION

NAMESPACE = "atari_dqn"


def _registration() -> dict[str, dict[str, Any]]:
    """The id (without namespace) and kwargs of every environment ale-py registers."""
    out: dict[str, dict[str, Any]] = {}
    for full in _atari_dqn.registered_ids():
        name = full.split("/", 1)[-1]
        settings = _atari_dqn.registered_settings(full)
        out[name] = settings
    return out


_REGISTERED = _registration()


def registered_ids() -> list[str]:
    """Every id this package registers, under its namespace (``atari_dqn/Breakout-v5``)."""
    return [f"{NAMESPACE}/{name}" for name in _REGISTERED]


def _register() -> None:
    for name, kwargs in _REGISTERED.items():
        env_id = f"{NAMESPACE}/{name}"
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="atari_dqn.env:AtariEnv", kwargs=kwargs)


_register()


def make(id: str, **kwargs: Any) -> gymnasium.Env:
    """``gymnasium.make(id, **kwargs)`` of ale-py, on atari-dqn's emulator.

    ``id`` is an id ale-py registers, with or without its ``ALE/`` namespace, or the same under
    ``atari_dqn/``; the keyword arguments are ale-py's (``obs_type``, ``frameskip``,
    ``repeat_action_probability``, ``full_action_space``, ``mode``, ``difficulty``,
    ``max_num_frames_per_episode``, ``render_mode``) and Gymnasium's own.
    """
    if not isinstance(id, str):
        raise TypeError(f"an environment id is a string such as 'ALE/Breakout-v5', got {id!r}")
    name = id.split("/", 1)[1] if id.startswith(("ALE/", f"{NAMESPACE}/")) else id
    if name not in _REGISTERED:
        # The Rust side knows every spelling and suggests the nearest ids.
        _atari_dqn.registered_settings(id)
        raise gymnasium.error.NameNotFound(
            f"{id} is not an id ale-py registers; try one of {registered_ids()[:3]} ..."
        )
    return gymnasium.make(f"{NAMESPACE}/{name}", **kwargs)
