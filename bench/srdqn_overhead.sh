#!/usr/bin/env bash
# The symbolic overhead (issue: SR-DQN, item 8) on DoorKey-8x8 with 2 keys, one run:
# - DQN against DQN + the advisor in `observe` mode (consulted and logged, never acted on):
#   the two take the very same steps, so their throughput ratio is the cost of the symbolic
#   part alone (features, reasoning, memo), including its effect on the caches;
# - full SR-DQN for reference (its trajectories differ: twice as many, shorter episodes);
# - the advisor's own time per step, measured inside the loop.
# Usage: bench/srdqn_overhead.sh [STEPS] [SEEDS]   (defaults 500000 and 3)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-500000}
seeds=${2:-3}
cargo build -q --release -p srdqn
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
tmp=$(mktemp -d)
for seed in $(seq 0 $((seeds - 1))); do
  for variant in dqn observe srdqn; do
    case $variant in
      dqn) config=configs/doorkey8_2keys_dqn.toml; extra=() ;;
      observe) config=configs/doorkey8_2keys_srdqn.toml; extra=(--set advisor.mode=observe) ;;
      srdqn) config=configs/doorkey8_2keys_srdqn.toml; extra=() ;;
    esac
    ./target/release/srdqn train --config "$config" --seed "$seed" "${extra[@]}" \
      --set "budget.total_timesteps=$steps" --set eval.n_eval_episodes=0 \
      --out "$tmp/$variant-seed$seed" --quiet >/dev/null 2>&1
  done
done
python3 - "$tmp" "$seeds" <<'PY'
import csv, json, statistics, sys
tmp, seeds = sys.argv[1], int(sys.argv[2])
def sps(v):
    return [json.load(open(f"{tmp}/{v}-seed{s}/summary.json"))["steps_per_second"] for s in range(seeds)]
rates = {v: sps(v) for v in ("dqn", "observe", "srdqn")}
for v, r in rates.items():
    print(f"{v:<8} steps/s: " + ", ".join(f"{x:,.0f}" for x in r))
med = {v: statistics.median(r) for v, r in rates.items()}
print(f"symbolic overhead (same steps): observe/DQN = {med['observe'] / med['dqn']:.3f} "
      f"({100 * (1 - med['observe'] / med['dqn']):.1f}% slower)")
print(f"full SR-DQN/DQN = {med['srdqn'] / med['dqn']:.3f} (different trajectories)")
for v in ("observe", "srdqn"):
    ns, share = [], []
    for k in range(seeds):
        rows = list(csv.DictReader(open(f"{tmp}/{v}-seed{k}/episodes.csv")))
        steps = sum(int(r["length"]) for r in rows)
        ms = sum(float(r["advisor_ms"]) for r in rows)
        secs = json.load(open(f"{tmp}/{v}-seed{k}/summary.json"))["seconds"]
        ns.append(ms * 1e6 / steps)
        share.append(100 * ms / 1000 / secs)
    print(f"{v}: advisor time per step {statistics.median(ns):.0f} ns, "
          f"{statistics.median(share):.2f}% of run time")
PY
rm -rf "$tmp"
