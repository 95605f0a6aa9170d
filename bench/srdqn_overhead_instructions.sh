#!/usr/bin/env bash
# The symbolic overhead in instructions, which — unlike wall-clock time on a shared machine —
# repeat exactly: valgrind's callgrind counts the instructions of DQN and of DQN + the advisor
# in `observe` mode (the same steps, so the difference is the symbolic part alone), with the
# answer memo on (the default) and off. DoorKey-8x8 with 2 keys, STEPS env steps.
# Usage: bench/srdqn_overhead_instructions.sh [STEPS]   (default 20000; ~1 minute each)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-20000}
command -v valgrind >/dev/null || { echo "needs valgrind (apt-get install valgrind)"; exit 1; }
cargo build -q --release -p srdqn
tmp=$(mktemp -d)
count() {
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" ./target/release/srdqn train "$@" \
    --set "budget.total_timesteps=$steps" --set eval.n_eval_episodes=0 \
    --out "$tmp/run" --force --quiet >/dev/null 2>"$tmp/log"
  grep -o 'Collected : [0-9]*' "$tmp/log" | awk '{print $3}'
}
dqn=$(count --config configs/doorkey8_2keys_dqn.toml)
memo=$(count --config configs/doorkey8_2keys_srdqn.toml --set advisor.mode=observe)
nomemo=$(count --config configs/doorkey8_2keys_srdqn.toml --set advisor.mode=observe --set advisor.memo=false)
python3 - "$dqn" "$memo" "$nomemo" <<'PY'
import sys
d, m, n = map(int, sys.argv[1:])
print(f"instructions: DQN {d:,}; + advisor (memo) {m:,} (+{100 * (m / d - 1):.2f}%); "
      f"+ advisor (no memo) {n:,} (+{100 * (n / d - 1):.2f}%)")
PY
rm -rf "$tmp"
