#!/usr/bin/env bash
# The cost of the agent that solves DoorKey on its own (configs/doorkey8_srdqn_solo.toml:
# SR-DQN with the advice margin and 3-step returns) against the paper's DQN and SR-DQN on the
# same setting, DoorKey-8x8 with 1 key, and that learner with one-hot observations (per entry,
# per cell, per cell with two views stacked, and per cell with the object memory, with one view
# and with two, with and without advantage learning): the variants are trained in
# alternation, ROUNDS times each, same seed, no evaluations, so slow drifts of the machine hit
# all of them alike.
# Prints the steps per second (summary.json, training time only) of every run, each
# variant's mean, and its time per env step relative to DQN's.
#   [VARIANTS="dqn srdqn_solo ..."] bench/agent_speed.sh [STEPS=1000000] [ROUNDS=3]
# (VARIANTS: a subset of the case names below, dqn first; default all)
set -euo pipefail
STEPS=${1:-1000000}
ROUNDS=${2:-3}
cd "$(dirname "$0")/.."
. bench/lib.sh
cargo build --release -q -p srdqn
BIN=./target/release/srdqn
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
COMMON=(--set budget.total_timesteps="$STEPS" --set eval.n_eval_episodes=0 --quiet)
VARIANTS=${VARIANTS:-dqn dqn_nstep3 srdqn srdqn_solo srdqn_solo_onehot srdqn_solo_cells \
  srdqn_solo_cells_stack2 srdqn_solo_cells_objmem srdqn_solo_cells_objmem_al \
  srdqn_solo_cells_stack2_objmem srdqn_solo_cells_stack2_al}
case " $VARIANTS " in
  *" dqn "*) ;;
  *) echo "bench/agent_speed.sh: VARIANTS must include dqn, the base of every ratio" >&2; exit 2 ;;
esac
SR=(--set advisor.mode=both --set advisor.rho=0.8)
for r in $(seq 1 "$ROUNDS"); do
  for v in $VARIANTS; do
    case $v in
      dqn) args=(--config configs/paper/doorkey.toml) ;;
      dqn_nstep3) args=(--config configs/paper/doorkey.toml --set agent.extensions.n_step=3) ;;
      srdqn) args=(--config configs/paper/doorkey.toml "${SR[@]}") ;;
      srdqn_solo) args=(--config configs/doorkey8_srdqn_solo.toml) ;;
      srdqn_solo_onehot) args=(--config configs/doorkey8_srdqn_solo.toml --set agent.extensions.obs_encoding=one_hot) ;;
      srdqn_solo_cells) args=(--config configs/doorkey8_srdqn_solo.toml --set agent.extensions.obs_encoding=one_hot_cells) ;;
      srdqn_solo_cells_stack2) args=(--config configs/doorkey8_srdqn_solo.toml --set agent.extensions.obs_encoding=one_hot_cells --set agent.extensions.frame_stack=2) ;;
      srdqn_solo_cells_objmem) args=(--config configs/doorkey8_srdqn_solo.toml --set agent.extensions.obs_encoding=one_hot_cells --set agent.extensions.object_memory=true) ;;
      srdqn_solo_cells_objmem_al) args=(--config configs/doorkey8_srdqn_solo.toml --set agent.extensions.obs_encoding=one_hot_cells --set agent.extensions.object_memory=true --set agent.extensions.advantage_learning=0.9) ;;
      srdqn_solo_cells_stack2_al) args=(--config configs/doorkey8_srdqn_solo.toml --set agent.extensions.obs_encoding=one_hot_cells --set agent.extensions.frame_stack=2 --set agent.extensions.advantage_learning=0.9) ;;
      srdqn_solo_cells_stack2_objmem) args=(--config configs/doorkey8_srdqn_solo.toml --set agent.extensions.obs_encoding=one_hot_cells --set agent.extensions.frame_stack=2 --set agent.extensions.object_memory=true) ;;
      *) echo "bench/agent_speed.sh: unknown variant $v" >&2; exit 2 ;;
    esac
    $BIN train "${args[@]}" "${COMMON[@]}" --out "$TMP/$v-$r" > /dev/null
    echo "round $r $v $(sps "$TMP/$v-$r")" | tee -a "$TMP/all.txt"
  done
done
variant_means "$TMP/all.txt" dqn
