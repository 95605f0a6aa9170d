#!/usr/bin/env bash
# The cost of the agent that solves DoorKey on its own (configs/doorkey8_srdqn_solo.toml:
# SR-DQN with the advice margin and 3-step returns) against the paper's DQN and SR-DQN on the
# same setting, DoorKey-8x8 with 1 key: the variants are trained in alternation, ROUNDS times
# each, same seed, no evaluations, so slow drifts of the machine hit all of them alike.
# Prints the steps per second (summary.json, training time only) of every run, each
# variant's mean, and its time per env step relative to DQN's.
#   bench/agent_speed.sh [STEPS=1000000] [ROUNDS=3]
set -euo pipefail
STEPS=${1:-1000000}
ROUNDS=${2:-3}
cd "$(dirname "$0")/.."
cargo build --release -q -p srdqn
BIN=./target/release/srdqn
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
COMMON=(--set budget.total_timesteps="$STEPS" --set eval.n_eval_episodes=0 --quiet)
SR=(--set advisor.mode=both --set advisor.rho=0.8)
for r in $(seq 1 "$ROUNDS"); do
  for v in dqn dqn_nstep3 srdqn srdqn_solo; do
    case $v in
      dqn) args=(--config configs/paper/doorkey.toml) ;;
      dqn_nstep3) args=(--config configs/paper/doorkey.toml --set agent.n_step=3) ;;
      srdqn) args=(--config configs/paper/doorkey.toml "${SR[@]}") ;;
      srdqn_solo) args=(--config configs/doorkey8_srdqn_solo.toml) ;;
    esac
    $BIN train "${args[@]}" "${COMMON[@]}" --out "$TMP/$v-$r" > /dev/null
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
    print(f"{v:11s} {mean[v]:9.0f} steps/s (min {min(x):.0f}, max {max(x):.0f}, n {len(x)})"
          f"  {100 * (mean['dqn'] / mean[v] - 1):+6.1f}% time per env step vs DQN")
PY
