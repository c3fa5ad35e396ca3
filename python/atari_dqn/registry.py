"""The ids: every environment ale-py 0.12.1 registers, with the keyword arguments it registers
it with, registered again in Gymnasium under this package's namespace (``atari_dqn/``)."""

from __future__ import annotations

from typing import Any

import gymnasium

from . import _atari_dqn

NAMESPACE = "atari_dqn"

#: The id without namespace (``Breakout-v5``, ``BreakoutNoFrameskip-v4``) and its kwargs.
REGISTERED: dict[str, dict[str, Any]] = {
    full.split("/", 1)[-1]: _atari_dqn.registered_settings(full)
    for full in _atari_dqn.registered_ids()
}


def registered_ids() -> list[str]:
    """Every id this package registers, under its namespace (``atari_dqn/Breakout-v5``)."""
    return [f"{NAMESPACE}/{name}" for name in REGISTERED]


def resolve(id: str) -> tuple[str, dict[str, Any]]:
    """The registered name of ``id`` (an id ale-py registers, with or without ``ALE/``, or
    under ``atari_dqn/``) and its keyword arguments; the error an unknown id deserves."""
    if not isinstance(id, str):
        raise TypeError(f"an environment id is a string such as 'ALE/Breakout-v5', got {id!r}")
    name = id.split("/", 1)[1] if id.startswith(("ALE/", f"{NAMESPACE}/")) else id
    if name not in REGISTERED:
        # The Rust side knows every spelling, and suggests the nearest ids.
        _atari_dqn.registered_settings(id)
        raise gymnasium.error.NameNotFound(
            f"{id} is not an id ale-py registers (gym's Deterministic ids are not); give one "
            f"such as {registered_ids()[0]}"
        )
    return name, dict(REGISTERED[name])


def register() -> None:
    for name, kwargs in REGISTERED.items():
        env_id = f"{NAMESPACE}/{name}"
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="atari_dqn.env:AtariEnv", kwargs=kwargs)
