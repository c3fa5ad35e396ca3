#!/bin/sh
# Builds the reference environment of tools/*.py (the versions of tools/requirements.txt) in
# .venv at the repository root, or in the directory given:
#
#     tools/make_venv.sh [DIR]
#
# then prints the line that points the benchmarks (`atari-dqn bench ...`) at it. Needs Python
# 3.11 or later with its venv module (Debian: apt install python3-venv); PYTHON=python3.X
# picks the interpreter.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
venv=${1:-"$root/.venv"}
python=${PYTHON:-python3}
if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "error: $python is older than Python 3.11 (the tools use tomllib); set PYTHON=python3.11" >&2
    exit 1
fi
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install -r "$root/tools/requirements.txt"
venv=$(cd "$venv" && pwd)
echo "reference environment ready: $venv"
echo "run the tools as: $venv/bin/python tools/<script>.py"
echo "for the benchmarks: export ATARI_DQN_PYTHON=$venv/bin/python"
