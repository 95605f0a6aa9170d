#!/usr/bin/env bash
# Python steps per second of srdqn.DoorKeyVectorEnv vs MiniGrid in SyncVectorEnv, N = 1, 16, 64.
# Usage: bench/py_vector_env.sh [SECONDS_PER_CASE]   (builds the package: tools/py_dev.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
tools/py_dev.sh
exec crates/py/.venv/bin/python bench/py_vector_env.py "$@"
