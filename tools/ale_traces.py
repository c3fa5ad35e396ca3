#!/usr/bin/env python3
"""Record the emulator's reference traces with ale-py 0.12.1 (the fixtures of crates/ale/tests).

For each of the seven DQN games it plays a seeded sequence of random actions, each held for a
random number of frames (so paddles and joysticks travel), through the `emulate` protocol of
tools/ale_emulate.py: one JSON line per frame (RAM, screen MD5, reward, lives, game over) and a
reset line after every game over; one more Breakout trace uses sticky actions
(repeat_action_probability 0.25, random_seed 7). A game is recorded until it has seen at least MIN_FRAMES frames
and MIN_GAME_OVERS game overs, or MAX_FRAMES frames. The traces are written zlib-compressed:

    python3 tools/ale_traces.py crates/ale/tests/traces
"""
import io
import pathlib
import random
import sys
import zlib

import ale_py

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


def main():
    if ale_py.__version__ != PINNED:
        sys.exit(f"need ale-py {PINNED}, found {ale_py.__version__}")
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
