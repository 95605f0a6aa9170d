#!/usr/bin/env bash
# Creates bench/.venv-sb3 with Stable-Baselines3 2.9.2, torch (from PyPI: a CUDA build that runs
# on the CPU) and MiniGrid 3.2.0, for the comparison scripts in bench/. Not needed by cargo.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=bench/.venv-sb3
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import stable_baselines3, minigrid" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q "stable-baselines3==2.9.2" "minigrid==3.2.0"
fi
"$venv/bin/python" -c "import stable_baselines3, torch, minigrid; print('sb3', stable_baselines3.__version__, 'torch', torch.__version__, 'minigrid', minigrid.__version__)"
