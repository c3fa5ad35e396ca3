"""The ROMs: found and installed as the command line's ``atari-dqn roms install`` does (ale-py's
wheel, through pip), in ``$ATARI_DQN_ROMS``, else ``~/.local/share/atari-dqn/roms``."""

from __future__ import annotations

from . import _atari_dqn


def install() -> int:
    """Installs every ROM ale-py ships (downloading its wheel with pip); returns the count."""
    count, _ = _atari_dqn.install_roms()
    return count


def directory() -> str:
    """Where the ROMs are looked for and installed."""
    return _atari_dqn.rom_dir()
