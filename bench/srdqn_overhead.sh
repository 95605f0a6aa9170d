#!/usr/bin/env bash
# The symbolic overhead (issue: SR-DQN, item 8): training throughput of SR-DQN and DQN on
# DoorKey-8x8 with 2 keys, identical settings, alternating in one run; plus the advisor's
# own time per step (features + reasoning) measured inside the loop.
# Usage: bench/srdqn_overhead.sh [STEPS] [SEEDS]   (defaults 500000 and 3)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-500000}
seeds=${2:-3}
cargo build -q --release -p srdqn
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
tmp=$(mktemp -d)
for seed in $(seq 0 $((seeds - 1))); do
  for algo in dqn srdqn; do
    ./target/release/srdqn train --config "configs/doorkey8_2keys_$algo.toml" --seed "$seed" \
      --set "budget.total_timesteps=$steps" --set eval.n_eval_episodes=0 \
      --out "$tmp/$algo-seed$seed" --quiet >/dev/null 2>&1
  done
done
python3 - "$tmp" "$seeds" <<'PY'
import csv, json, statistics, sys
tmp, seeds = sys.argv[1], int(sys.argv[2])
def sps(algo):
    return [json.load(open(f"{tmp}/{algo}-seed{s}/summary.json"))["steps_per_second"] for s in range(seeds)]
d, s = sps("dqn"), sps("srdqn")
print("DQN    steps/s:", ", ".join(f"{x:,.0f}" for x in d))
print("SR-DQN steps/s:", ", ".join(f"{x:,.0f}" for x in s))
print(f"median ratio SR-DQN/DQN: {statistics.median(s) / statistics.median(d):.3f}")
ns, share = [], []
for k in range(seeds):
    rows = list(csv.DictReader(open(f"{tmp}/srdqn-seed{k}/episodes.csv")))
    steps = sum(int(r["length"]) for r in rows)
    ms = sum(float(r["advisor_ms"]) for r in rows)
    secs = json.load(open(f"{tmp}/srdqn-seed{k}/summary.json"))["seconds"]
    ns.append(ms * 1e6 / steps)
    share.append(100 * ms / 1000 / secs)
print(f"advisor time per step (features + reasoning, memo on): {statistics.median(ns):.0f} ns; "
      f"share of SR-DQN run time: {statistics.median(share):.2f}%")
PY
rm -rf "$tmp"
