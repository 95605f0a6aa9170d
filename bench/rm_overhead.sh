#!/usr/bin/env bash
# RM-DQN's cost per env step against DQN on DoorKey-8x8 (1 key): the three
# variants (DQN, RM-DQN, RM-DQN with CRM) are trained in alternation, ROUNDS times each, with
# the same config and seed, so slow drifts of the machine hit all of them alike. Prints the
# steps per second (summary.json, training time only) of every run and the mean of each
# variant, and RM-DQN's extra time per step relative to DQN.
#   bench/rm_overhead.sh [STEPS=100000] [ROUNDS=5]
set -euo pipefail
STEPS=${1:-100000}
ROUNDS=${2:-5}
cd "$(dirname "$0")/.."
cargo build --release -q -p srdqn
BIN=./target/release/srdqn
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
CONFIG=configs/doorkey8_2keys_dqn.toml
COMMON=(--set env.keys=1 --set budget.total_timesteps="$STEPS" --set eval.n_eval_episodes=0 --quiet)
declare -A SETS=(
  [dqn]=""
  [rm]="reward_machine.crm=false"
  [rm_crm]="reward_machine.crm=true"
)
for r in $(seq 1 "$ROUNDS"); do
  for v in dqn rm rm_crm; do
    extra=()
    [[ -n "${SETS[$v]}" ]] && extra=(--set "${SETS[$v]}")
    $BIN train --config "$CONFIG" "${COMMON[@]}" "${extra[@]}" --out "$TMP/$v-$r" > /dev/null
    sps=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps_per_second'])" "$TMP/$v-$r/summary.json")
    echo "round $r $v $sps" | tee -a "$TMP/all.txt"
  done
done
python3 - "$TMP/all.txt" <<'PY'
import sys, statistics as st
rows = [l.split() for l in open(sys.argv[1])]
by = {}
for _, _, v, sps in rows:
    by.setdefault(v, []).append(float(sps))
mean = {v: st.mean(x) for v, x in by.items()}
for v, x in by.items():
    print(f"{v:7s} {mean[v]:9.0f} steps/s (min {min(x):.0f}, max {max(x):.0f}, n {len(x)})")
for v in ("rm", "rm_crm"):
    # time per step relative to DQN: (1/sps_v) / (1/sps_dqn) - 1
    print(f"{v}: {100 * (mean['dqn'] / mean[v] - 1):+.1f}% time per env step vs DQN")
PY
