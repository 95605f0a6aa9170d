#!/usr/bin/env bash
# First evidence of the paper's claim (issue: SR-DQN, item 9): DoorKey-8x8 with 2 keys, SR-DQN
# (ε_i = 1, ε_f = ε_r = 0.3, ρ = 0.8) against DQN with identical settings, 5 seeds each.
# Usage: bench/srdqn_vs_dqn.sh [STEPS] [SEEDS] [OUT] [KEY=VALUE...]
#   defaults 5000000, 5, runs/srdqn_vs_dqn; extra KEY=VALUE are config overrides for both
#   (e.g. agent.gamma=0.99). About 2 minutes per run on one core.
# Results: OUT/{srdqn,dqn}-seedN/, summary printed by bench/compare_runs.py.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-5000000}
seeds=${2:-5}
out=${3:-runs/srdqn_vs_dqn}
shift $(( $# < 3 ? $# : 3 ))
sets=()
for kv in "$@"; do sets+=(--set "$kv"); done
mkdir -p "$out"
cargo build -q --release -p srdqn
for seed in $(seq 0 $((seeds - 1))); do
  for algo in srdqn dqn; do
    ./target/release/srdqn train --config "configs/doorkey8_2keys_$algo.toml" --seed "$seed" \
      --set "budget.total_timesteps=$steps" --set "eval.eval_freq=$((steps / 20))" "${sets[@]}" \
      --out "$out/$algo-seed$seed" --force --quiet > "$out/$algo-seed$seed.log"
  done
  echo "seed $seed done"
done
python3 bench/compare_runs.py "$out" srdqn dqn "$seeds"
