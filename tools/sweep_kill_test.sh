#!/usr/bin/env bash
# A sweep killed with SIGKILL at random moments and restarted, again and again, must end with
# the same run folders as an uninterrupted sweep: every config.toml, model.bin, evals.csv,
# and episodes.csv without its timing columns (advisor_ms, wall_time; found by name).
#
# Usage: tools/sweep_kill_test.sh EXPERIMENT.toml [KILLS]   (default 12 kills)
# Environment: SRDQN=PATH (default target/release/srdqn; never built here),
#              SEED=N for the random delays (default: from $RANDOM; printed).
# Each round starts the sweep in the background, waits a random 0.05–0.8 s, and sends
# SIGKILL (the whole process, every worker thread with it); a round in which the sweep
# finishes before its kill ends the loop early. Then a last rerun completes the sweep, an
# uninterrupted sweep runs into a second folder, and the two trees are compared.
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 EXPERIMENT.toml [KILLS]" >&2; exit 2; }
REPO=$(cd "$(dirname "$0")/.." && pwd)
EXP=$1
KILLS=${2:-12}
SRDQN=${SRDQN:-$REPO/target/release/srdqn}
[ -x "$SRDQN" ] || { echo "no srdqn binary at $SRDQN (cargo build --release -p srdqn)" >&2; exit 1; }
SEED=${SEED:-$RANDOM}
RANDOM=$SEED
echo "sweep_kill_test: $EXP, up to $KILLS kills, delay seed $SEED"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
killed=0
for round in $(seq 1 "$KILLS"); do
  "$SRDQN" sweep "$EXP" --out "$tmp/killed" --quiet 2>>"$tmp/log" &
  pid=$!
  ms=$(( RANDOM % 750 + 50 ))
  delay=$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))
  sleep "$delay"
  if kill -9 "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null || true
    killed=$((killed + 1))
    echo "round $round: SIGKILL after ${delay}s"
  else
    wait "$pid"
    echo "round $round: the sweep finished before its kill"
    break
  fi
done
"$SRDQN" sweep "$EXP" --out "$tmp/killed" --quiet 2>>"$tmp/log"
"$SRDQN" sweep "$EXP" --out "$tmp/whole" --quiet 2>>"$tmp/log"
python3 - "$tmp/whole" "$tmp/killed" <<'PY'
import os, sys
whole, killed = sys.argv[1], sys.argv[2]
def runs(root):
    out = {}
    for d, _, files in os.walk(root):
        if "config.toml" in files:
            out[os.path.relpath(d, root)] = d
    return out
a, b = runs(whole), runs(killed)
bad = []
if sorted(a) != sorted(b):
    bad.append(f"run folders differ: {sorted(set(a) ^ set(b))}")
def episodes(path):
    lines = open(path).read().splitlines()
    head = lines[0].split(",")
    keep = [i for i, c in enumerate(head) if c not in ("advisor_ms", "wall_time")]
    return [[row.split(",")[i] for i in keep] for row in lines]
for run in sorted(set(a) & set(b)):
    for f in ("config.toml", "model.bin", "evals.csv"):
        if open(os.path.join(a[run], f), "rb").read() != open(os.path.join(b[run], f), "rb").read():
            bad.append(f"{run}/{f}")
    if episodes(os.path.join(a[run], "episodes.csv")) != episodes(os.path.join(b[run], "episodes.csv")):
        bad.append(f"{run}/episodes.csv")
    if not os.path.exists(os.path.join(b[run], "summary.json")):
        bad.append(f"{run}: not complete")
if bad:
    print("FAIL:", *bad, sep="\n  ")
    sys.exit(1)
print(f"OK: {len(a)} runs identical to an uninterrupted sweep")
PY
echo "sweep_kill_test: $killed kills"
