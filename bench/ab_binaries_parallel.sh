#!/usr/bin/env bash
# As bench/ab_binaries.sh, but OLD and NEW run at the same time, one per core (`taskset`, the
# cores swapped every pair), so that load from outside (other VMs on the host, another user's
# builds) slows both alike instead of whichever ran when it came. On a 2-core machine this is
# also how the reproduction runs (two jobs). Prints each run's steps per second (summary.json,
# training time only), NEW's gain per pair and the median, and checks that both wrote the
# same model.bin.
#   bench/ab_binaries_parallel.sh OLD_BIN NEW_BIN [PAIRS=4] [TRAIN ARGS...]
# Default TRAIN ARGS: the reproduction's SR-DQN on DoorKey-8x8 with 4 keys, 1M steps.
set -euo pipefail
OLD=$(realpath "$1"); NEW=$(realpath "$2"); PAIRS=${3:-4}
shift 3 2>/dev/null || shift $#
cd "$(dirname "$0")/.."
. bench/lib.sh
ARGS=("$@")
[[ ${#ARGS[@]} -eq 0 ]] && ARGS=("${AB_DEFAULT_ARGS[@]}")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for p in $(seq 1 "$PAIRS"); do
  co=$((p % 2)); cn=$((1 - co))
  taskset -c "$co" "$OLD" train "${ARGS[@]}" --set eval.n_eval_episodes=0 --quiet \
    --out "$TMP/old-$p" > /dev/null 2>&1 &
  po=$!
  taskset -c "$cn" "$NEW" train "${ARGS[@]}" --set eval.n_eval_episodes=0 --quiet \
    --out "$TMP/new-$p" > /dev/null 2>&1 &
  pn=$!
  wait "$po"; wait "$pn"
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
