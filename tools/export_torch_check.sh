#!/usr/bin/env bash
# Check exported weights (`srdqn export`, `Policy.export`) in real PyTorch and Stable-Baselines3:
# tools/export_torch_check.py trains tiny runs, exports them, loads each file into an
# nn.Sequential (and, for MLPs, SB3's DQNPolicy) and compares their Q-values with the Rust
# network's. Not run by CI (torch is large); run it by hand after changing the export.
#
# Uses the virtual environment tools/.venv-torch (gitignored; shared with nn_parity.sh), adding
# safetensors, stable-baselines3, gymnasium and maturin to its torch and numpy from PyPI (the
# PyPI torch wheel is a ~5.5 GB CUDA build; it runs on the CPU), and builds the srdqn package
# into it (maturin develop --release; CARGO_TARGET_DIR is honoured).
#
# Usage: bash tools/export_torch_check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=tools/.venv-torch
packages=(torch numpy "safetensors>=0.4" stable-baselines3 "gymnasium>=1.0,<2" "maturin>=1.7,<2")
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c 'import torch, numpy, safetensors, stable_baselines3, gymnasium, maturin' 2>/dev/null; then
    "$VENV/bin/pip" install --disable-pip-version-check "${packages[@]}"
fi
root=$(pwd)
(cd crates/py && VIRTUAL_ENV="$root/$VENV" PATH="$root/$VENV/bin:$PATH" maturin develop --release --quiet)
"$VENV/bin/python" tools/export_torch_check.py
