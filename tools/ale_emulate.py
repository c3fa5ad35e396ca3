#!/usr/bin/env python3
"""The reference for `atari-dqn emulate`: the same protocol, run by ale-py 0.12.1.

    .venv/bin/python tools/ale_emulate.py --game breakout --actions FILE --out FILE
    .venv/bin/python tools/ale_emulate.py --rom PATH --actions FILE --out FILE

(.venv: the reference environment, built by tools/make_venv.sh from tools/requirements.txt.)

FILE holds one ALE action id (0-17, the full action set) per line. The machine starts as after
ALE's loadROM with random_seed 0 and sticky actions off. For each id it emulates one frame
(`act`) and writes one JSON line

    {"f": index, "a": id, "r": reward, "l": lives, "t": game_over, "ram": "<256 hex>", "scr": "<md5>"}

where scr is the MD5 of the screen's palette indices (row-major). After a frame that ends the game
it calls reset_game and writes {"reset": true}.
"""
import argparse
import hashlib
import json
import sys

import ale_py
import ale_py.roms
import numpy as np

PINNED = "0.12.1"


def open_ale(rom_path):
    ale = ale_py.ALEInterface()
    ale.setLoggerMode(ale_py.LoggerMode.Error)
    ale.setInt("random_seed", 0)
    ale.setFloat("repeat_action_probability", 0.0)
    ale.loadROM(str(rom_path))
    return ale


def frame_line(ale, index, action, reward):
    ram = ale.getRAM()
    screen = np.ascontiguousarray(ale.getScreen(), dtype=np.uint8)
    return json.dumps({
        "f": index,
        "a": action,
        "r": int(reward),
        "l": int(ale.lives()),
        "t": bool(ale.game_over()),
        "ram": bytes(ram).hex(),
        "scr": hashlib.md5(screen.tobytes()).hexdigest(),
    })


def run(ale, actions, out):
    for i, a in enumerate(actions):
        r = ale.act(ale_py.Action(a))
        out.write(frame_line(ale, i, a, r) + "\n")
        if ale.game_over():
            ale.reset_game()
            out.write('{"reset": true}\n')


def main():
    if ale_py.__version__ != PINNED:
        sys.exit(f"need ale-py {PINNED}, found {ale_py.__version__}")
    p = argparse.ArgumentParser()
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--game")
    g.add_argument("--rom")
    p.add_argument("--actions", required=True)
    p.add_argument("--out", required=True)
    args = p.parse_args()
    rom = args.rom or ale_py.roms.get_rom_path(args.game)
    actions = [int(line) for line in open(args.actions) if line.strip()]
    with open(args.out, "w") as out:
        run(open_ale(rom), actions, out)


if __name__ == "__main__":
    main()
