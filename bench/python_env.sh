#!/usr/bin/env bash
# The Rust learner stepping MiniGrid's own DoorKey-8x8 from Python, against a random-action
# Python loop over the same environment (and SB3's DQN with --sb3: bench/sb3_setup.sh's venv).
# Usage: bench/python_env.sh [--steps N] [--repeats R] [--sb3]
set -euo pipefail
cd "$(dirname "$0")/.."
tools/py_dev.sh
lscpu | grep 'Model name'
exec crates/py/.venv/bin/python bench/python_env.py "$@"
