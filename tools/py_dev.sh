#!/usr/bin/env bash
# The Python package `srdqn` (crates/py): create its virtual environment, build it, test it.
#
# Usage (from anywhere in the repository):
#   tools/py_dev.sh           venv + build + install (maturin develop --release)
#   tools/py_dev.sh test      the above, then clippy and fmt on crates/py and its pytest suite
#
# The venv is crates/py/.venv (gitignored; PYTHON=python3.X picks the interpreter, >= 3.9).
# It gets maturin, gymnasium 1.x, numpy, pytest, safetensors (to read exported weights),
# TensorBoard (its event reader checks ours), and for the differential tests minigrid 3.2.0
# and clingo 5.8.3; pip is only asked again when this script's package list changes.
# crates/py is its own Cargo workspace (excluded from the main one, so `cargo test --workspace`
# needs no Python), with its own Cargo.lock and target folder.
set -euo pipefail

mode=${1:-install}
case "$mode" in install | test) ;; *) echo "usage: $0 [install|test]" >&2; exit 2 ;; esac

root=$(cd "$(dirname "$0")/.." && pwd)
crate="$root/crates/py"
venv="$crate/.venv"
python=${PYTHON:-python3}

packages=("maturin>=1.7,<2" "gymnasium>=1.0,<2" "numpy>=1.21" "pytest>=7" "safetensors>=0.4" "tensorboard>=2.14" "minigrid==3.2.0" "clingo==5.8.3")

if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
stamp="$venv/.srdqn-packages"
if [ "$(cat "$stamp" 2>/dev/null)" != "${packages[*]}" ]; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "${packages[@]}"
    echo "${packages[*]}" >"$stamp"
fi

cd "$crate"
# maturin develop installs into the venv it is run from (VIRTUAL_ENV).
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" maturin develop --release --quiet

if [ "$mode" = test ]; then
    cargo fmt --check
    cargo clippy --release --all-targets --locked -- -D warnings
    "$venv/bin/python" -m pytest -q tests
fi
