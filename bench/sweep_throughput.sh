#!/usr/bin/env bash
# Throughput of `srdqn sweep` on all cores against one run alone, measured side by side in one
# invocation: a sweep of 2 runs on 2 threads (--jobs 2) and the first of those runs alone
# (--shard 0/2 --jobs 1), alternated ROUNDS times in the order alone, pair, pair, alone, ... so
# a steady drift of the machine favours neither. Env steps per second come from each run's
# summary.json (training alone; the final files excluded). Prints per round and the ratio
# pair / alone of the medians. Needs an otherwise idle machine.
# Usage: bench/sweep_throughput.sh [ROUNDS]   (default 4; about 15 s per round here)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-4}
cargo build -q --release -p srdqn
bin=./target/release/srdqn
exp=experiments/bench_throughput.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sps() { python3 -c 'import json,sys; print(sum(json.load(open(f))["steps_per_second"] for f in sys.argv[1:]))' "$@"; }
alone=() pair=()
for r in $(seq 1 "$rounds"); do
  for kind in $([ $((r % 2)) = 1 ] && echo "alone pair" || echo "pair alone"); do
    out="$tmp/$kind-$r"
    if [ "$kind" = alone ]; then
      $bin sweep "$exp" --out "$out" --shard 0/2 --jobs 1 --quiet 2>/dev/null
      v=$(sps "$out"/run/seed0/summary.json); alone+=("$v")
    else
      $bin sweep "$exp" --out "$out" --jobs 2 --quiet 2>/dev/null
      v=$(sps "$out"/run/seed0/summary.json "$out"/run/seed1/summary.json); pair+=("$v")
    fi
    printf 'round %d %-5s %10.0f env steps/s\n' "$r" "$kind" "$v"
  done
done
python3 - "${alone[*]}" "${pair[*]}" <<'PY'
import statistics, sys
a = [float(x) for x in sys.argv[1].split()]
p = [float(x) for x in sys.argv[2].split()]
ma, mp = statistics.median(a), statistics.median(p)
print(f"one run alone: median {ma:,.0f} env steps/s; two runs on two threads: median {mp:,.0f}")
print(f"sweep of 2 jobs / one run alone: {mp / ma:.2f}x")
PY
