#!/usr/bin/env python3
"""Record the emulator's reference traces with ale-py 0.12.1 (the fixtures of crates/ale/tests).

For each of the seven DQN games it plays a seeded sequence of random actions, each held for a
random number of frames (so paddles and joysticks travel), through the `emulate` protocol of
tools/ale_emulate.py: one JSON line per frame (RAM, screen MD5, reward, lives, game over) and a
reset line after every game over; one more Breakout trace uses sticky actions
(repeat_action_probability 0.25, random_seed 7). A game is recorded until it has seen at least MIN_FRAMES frames
and MIN_GAME_OVERS game overs, or MAX_FRAMES frames. The traces are written zlib-compressed:

    .venv/bin/python tools/ale_traces.py crates/ale/tests/traces

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)

With `--games`, it records the compact traces of every game ALE registers (or of the games
named after it) into crates/ale/tests/games, one `<id>.trace.z` (or `<id>-mode<N>.trace.z` for
the non-default modes of MODE_TRACES) each:

    .venv/bin/python tools/ale_traces.py --games crates/ale/tests/games [ID ...]

A compact trace starts with one JSON line: the game, its MD5, the mode and difficulty played,
and what ALE reports about the game (minimal and legal action sets, modes, difficulties). Then
one line per frame, `action reward lives game_over hash`, where hash is 8 hex digits: the low
16 bits of the CRC-32 of RAM, then those of the CRC-32 of the screen's palette indices; and
`R` after each game over, when ALE's reset_game runs. Random actions from the full set, held
for 1-24 frames, until COMPACT_MIN_FRAMES frames and one game over, or COMPACT_MAX_FRAMES.
"""
import hashlib
import io
import json
import pathlib
import random
import sys
import zlib

import ale_py
import ale_py.roms
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from ale_emulate import PINNED, frame_line, open_ale  # noqa: E402

GAMES = ["breakout", "pong", "space_invaders", "enduro", "qbert", "seaquest", "beam_rider"]
MIN_FRAMES = 5000
MIN_GAME_OVERS = 3
MAX_FRAMES = 16000


def record(game, seed, sticky=None):
    rng = random.Random(seed)
    ale = open_ale(ale_py.roms.get_rom_path(game))
    if sticky is not None:
        # Sticky actions drawn from ALE's own RNG: random_seed, then a fresh loadROM.
        random_seed, probability = sticky
        ale.setInt("random_seed", random_seed)
        ale.setFloat("repeat_action_probability", probability)
        ale.loadROM(str(ale_py.roms.get_rom_path(game)))
    out = io.StringIO()
    frames = game_overs = 0
    action, hold = 0, 0
    while frames < MAX_FRAMES and (frames < MIN_FRAMES or game_overs < MIN_GAME_OVERS):
        if hold == 0:
            action, hold = rng.randrange(18), rng.randint(1, 24)
        hold -= 1
        r = ale.act(ale_py.Action(action))
        out.write(frame_line(ale, frames, action, r) + "\n")
        frames += 1
        if ale.game_over():
            game_overs += 1
            ale.reset_game()
            out.write('{"reset": true}\n')
    return out.getvalue(), frames, game_overs


COMPACT_MIN_FRAMES = 3000
COMPACT_MAX_FRAMES = 12000
# Non-default modes recorded too (Machado et al. 2018's flavours): (game, mode, difficulty).
MODE_TRACES = [
    ("breakout", 12, 1),
    ("pong", 1, 2),
    ("space_invaders", 9, 0),
    ("freeway", 3, 1),
    ("adventure", 2, 1),
    ("asteroids", 128, 3),
    ("ms_pacman", 2, 0),
    ("video_cube", 101, 0),
    ("double_dunk", 5, 0),
    ("video_checkers", 11, 0),
]


def compact(game, seed, mode=None, difficulty=0):
    rng = random.Random(seed)
    rom = ale_py.roms.get_rom_path(game)
    ale = open_ale(rom)
    if mode is not None:
        ale.setMode(mode)
    if difficulty:
        ale.setDifficulty(difficulty)
    ale.reset_game()
    header = {
        "game": game,
        "md5": hashlib.md5(pathlib.Path(rom).read_bytes()).hexdigest(),
        "mode": int(mode if mode is not None else ale.getAvailableModes()[0]),
        "difficulty": difficulty,
        "minimal": [a.value for a in ale.getMinimalActionSet()],
        "legal": [a.value for a in ale.getLegalActionSet()],
        "modes": [int(m) for m in ale.getAvailableModes()],
        "difficulties": [int(d) for d in ale.getAvailableDifficulties()],
    }
    out = io.StringIO()
    out.write(json.dumps(header) + "\n")
    frames = game_overs = 0
    action, hold = 0, 0
    while frames < COMPACT_MAX_FRAMES and (frames < COMPACT_MIN_FRAMES or game_overs < 1):
        if hold == 0:
            action, hold = rng.randrange(18), rng.randint(1, 24)
        hold -= 1
        r = ale.act(ale_py.Action(action))
        ram = zlib.crc32(bytes(ale.getRAM())) & 0xFFFF
        screen = np.ascontiguousarray(ale.getScreen(), dtype=np.uint8)
        scr = zlib.crc32(screen.tobytes()) & 0xFFFF
        over = ale.game_over()
        out.write(f"{action} {int(r)} {int(ale.lives())} {int(over)} {ram:04x}{scr:04x}\n")
        frames += 1
        if over:
            game_overs += 1
            ale.reset_game()
            out.write("R\n")
    return out.getvalue(), frames, game_overs


# ROMs the wheel ships that ALE 0.12.1 has no game settings for (two-player games): its
# loadROM exits the process for them, so they are never opened.
NO_SETTINGS = {"combat", "joust", "maze_craze", "warlords"}


def all_games():
    roms = pathlib.Path(ale_py.roms.__file__).parent
    return sorted(p.stem for p in roms.glob("*.bin") if p.stem not in NO_SETTINGS)


def write_compact(dest, name, args):
    text, frames, overs = compact(*args)
    blob = zlib.compress(text.encode(), 9)
    (dest / f"{name}.trace.z").write_bytes(blob)
    print(f"{name}: {frames} frames, {overs} game overs, {len(blob)} bytes", flush=True)


def main_games(dest, only):
    dest.mkdir(parents=True, exist_ok=True)
    games = all_games()
    for i, game in enumerate(games):
        if not only or game in only:
            write_compact(dest, game, (game, 5000 + i))
    for j, (game, mode, difficulty) in enumerate(MODE_TRACES):
        if not only or game in only:
            write_compact(dest, f"{game}-mode{mode}", (game, 6000 + j, mode, difficulty))


def main():
    if ale_py.__version__ != PINNED:
        sys.exit(f"need ale-py {PINNED}, found {ale_py.__version__}")
    if sys.argv[1] == "--games":
        return main_games(pathlib.Path(sys.argv[2]), set(sys.argv[3:]))
    dest = pathlib.Path(sys.argv[1])
    dest.mkdir(parents=True, exist_ok=True)
    for i, game in enumerate(GAMES):
        text, frames, overs = record(game, seed=1000 + i)
        blob = zlib.compress(text.encode(), 9)
        (dest / f"{game}.jsonl.z").write_bytes(blob)
        print(f"{game}: {frames} frames, {overs} game overs, {len(blob)} bytes")
    # Sticky actions as ALE applies them (random_seed 7, repeat probability 0.25).
    text, frames, overs = record("breakout", seed=2000, sticky=(7, 0.25))
    blob = zlib.compress(text.encode(), 9)
    (dest / "breakout_sticky.jsonl.z").write_bytes(blob)
    print(f"breakout (sticky 0.25, seed 7): {frames} frames, {overs} game overs, {len(blob)} bytes")


if __name__ == "__main__":
    main()
