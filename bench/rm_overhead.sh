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
. bench/lib.sh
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
    echo "round $r $v $(sps "$TMP/$v-$r")" | tee -a "$TMP/all.txt"
  done
done
variant_means "$TMP/all.txt" dqn
