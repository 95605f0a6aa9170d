#!/usr/bin/env bash
# Times MiniGrid 3.2.0 (Python) and srdqn-env (Rust) side by side in one run, random actions
# with auto-reset and the observation every step, and prints the ratio.
# Usage: bench/env_vs_minigrid.sh [PY_STEPS] [RUST_STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
venv=bench/.venv-minigrid
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q "minigrid==3.2.0"
fi
py_steps=${1:-200000}
rust_steps=${2:-20000000}
cargo build -q --release -p srdqn-env --example throughput
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
py=$("$venv/bin/python" bench/minigrid_throughput.py "$py_steps")
rs=$(./target/release/examples/throughput "$rust_steps")
echo "$py"
echo "$rs"
python3 - "$py" "$rs" <<'PY'
import sys
py = {l.split()[0]: float(l.split()[1]) for l in sys.argv[1].splitlines()}
rs = {l.split()[0]: float(l.split()[1]) for l in sys.argv[2].splitlines()}
print(f"{'env':<28}{'MiniGrid steps/s':>18}{'srdqn steps/s':>16}{'ratio':>9}")
for name, ours in rs.items():
    theirs = py.get(name)
    if theirs:
        print(f"{name:<28}{theirs:>18,.0f}{ours:>16,.0f}{ours / theirs:>8,.0f}x")
    else:
        print(f"{name:<28}{'-':>18}{ours:>16,.0f}{'-':>9}")
PY
