#!/usr/bin/env bash
# Two builds of srdqn timed side by side: `srdqn train` with the same arguments, alternating
# OLD and NEW PAIRS times (so slow drifts of the machine hit both alike), no evaluations.
# Prints each run's steps per second (summary.json, training time only), NEW's gain per pair
# and the median gain, and checks that both wrote the same model.bin (a speed change must not
# change the bits).
#   bench/ab_binaries.sh OLD_BIN NEW_BIN [PAIRS=3] [TRAIN ARGS...]
# Default TRAIN ARGS: the reproduction's SR-DQN on DoorKey-8x8 with 4 keys, 1M steps.
set -euo pipefail
OLD=$(realpath "$1"); NEW=$(realpath "$2"); PAIRS=${3:-3}
shift 3 2>/dev/null || shift $#
cd "$(dirname "$0")/.."
. bench/lib.sh
ARGS=("$@")
[[ ${#ARGS[@]} -eq 0 ]] && ARGS=("${AB_DEFAULT_ARGS[@]}")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for p in $(seq 1 "$PAIRS"); do
  for v in old new; do
    bin=$OLD; [[ $v == new ]] && bin=$NEW
    "$bin" train "${ARGS[@]}" --set eval.n_eval_episodes=0 --quiet --out "$TMP/$v-$p" > /dev/null
  done
  cmp -s "$TMP/old-$p/model.bin" "$TMP/new-$p/model.bin" || { echo "pair $p: model.bin differs"; exit 1; }
  echo "pair $p: old $(sps "$TMP/old-$p") new $(sps "$TMP/new-$p") steps/s" | tee -a "$TMP/pairs.txt"
done
python3 - "$TMP/pairs.txt" <<'PY'
import sys, statistics as st
gains = []
for line in open(sys.argv[1]):
    w = line.split()
    old, new = float(w[3]), float(w[5])
    gains.append(100 * (new / old - 1))
print("gain per pair: " + ", ".join(f"{g:+.1f}%" for g in gains)
      + f"; median {st.median(gains):+.1f}%; model.bin identical in every pair")
PY
