#!/usr/bin/env bash
# Make the PyTorch parity fixtures for crates/nn (crates/nn/tests/data/*.json).
#
# Creates the virtual environment tools/.venv-torch (gitignored) with torch and numpy from PyPI
# (the PyPI torch wheel is a ~5.5 GB CUDA build; it runs on the CPU), then runs
# tools/nn_parity.py, which writes the fixtures. Python is never needed by cargo build/test:
# the fixtures are committed.
#
# Usage: bash tools/nn_parity.sh            # install if needed, then write fixtures
#        NN_PARITY_INSTALL_ONLY=1 bash tools/nn_parity.sh
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=tools/.venv-torch
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c 'import torch, numpy' 2>/dev/null; then
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --upgrade pip
    "$VENV/bin/pip" install torch numpy
fi
"$VENV/bin/python" -c 'import torch, numpy; print("torch", torch.__version__, "numpy", numpy.__version__)'
if [ -n "${NN_PARITY_INSTALL_ONLY:-}" ]; then
    exit 0
fi
"$VENV/bin/python" tools/nn_parity.py --out crates/nn/tests/data
