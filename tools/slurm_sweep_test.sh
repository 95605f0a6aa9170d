#!/usr/bin/env bash
# End-to-end check of experiments/slurm/sweep.sbatch on a local one-node Slurm cluster:
# a sweep run as a Slurm job array of shards, then gathered, must equal the same sweep run
# locally in one process.
#
# Usage (as root, from anywhere in the repository):
#   cargo build --release -p srdqn
#   tools/slurm_sweep_test.sh EXPERIMENT.toml
#
# Steps: start the cluster (tools/slurm_local.sh start; installs Slurm and munge if missing);
# `srdqn sweep EXPERIMENT --plan`; sbatch the shipped experiments/slurm/sweep.sbatch (4 shards
# unless SHARDS=N) into a temporary folder; poll `squeue` until the array has left the queue
# (no accounting here, so no sacct); check every task's log ends with "exit 0"; gather the
# shards (cp -a, refusing a run folder that two shards wrote); run
# `srdqn sweep EXPERIMENT --out LOCAL --jobs 2 --quiet`; compare the two trees: the same run
# folders, each with all of config.toml episodes.csv evals.csv summary.json model.bin run.log,
# and byte-identical config.toml, model.bin, evals.csv, and episodes.csv without its timing
# columns (advisor_ms, wall_time; found by name in the header). Exits 1 with a summary of the
# differences; the cluster is stopped on exit (trap) unless KEEP_CLUSTER=1.
#
# Environment:
#   SRDQN=PATH             binary to test (default: target/release/srdqn; never built here)
#   SHARDS=N               array tasks (default: the script's #SBATCH --array=0-3)
#   SLURM_SWEEP_TIMEOUT=S  seconds to wait for the array job (default 3600)
#   KEEP=1                 keep the temporary folder (it is always kept when the check fails)
#   KEEP_CLUSTER=1         leave the cluster running
set -euo pipefail

usage() { echo "usage: $0 EXPERIMENT.toml" >&2; exit 2; }
[ $# -eq 1 ] || usage
log() { printf 'slurm_sweep_test: %s\n' "$*" >&2; }
die() { log "error: $*"; exit 1; }

REPO=$(cd "$(dirname "$0")/.." && pwd)
EXP=$1
[ -f "$EXP" ] || die "no experiment file $EXP"
EXP=$(cd "$(dirname "$EXP")" && pwd)/$(basename "$EXP")
SRDQN=${SRDQN:-$REPO/target/release/srdqn}
case "$SRDQN" in /*) ;; *) SRDQN=$PWD/$SRDQN ;; esac
[ -x "$SRDQN" ] || die "no srdqn binary at $SRDQN: build it first with
    cargo build --release -p srdqn
  (this script builds nothing; set SRDQN=PATH to test another binary)"
SBATCH_SCRIPT=$REPO/experiments/slurm/sweep.sbatch
[ -f "$SBATCH_SCRIPT" ] || die "missing $SBATCH_SCRIPT"
TIMEOUT=${SLURM_SWEEP_TIMEOUT:-3600}
RUN_FILES=(config.toml episodes.csv evals.csv summary.json model.bin run.log)
TIMING_COLUMNS=(advisor_ms wall_time)

TMP=$(mktemp -d /tmp/srdqn_slurm_sweep.XXXXXX)
OUT=$TMP/slurm             # gathered tree; the shards write to $OUT.shards/<task>
LOCAL=$TMP/local
LOGS=$TMP/logs
mkdir -p "$LOGS"
JOB=
STATUS=1

cleanup() {
  local rc=$?
  set +e
  if [ -n "$JOB" ] && [ -n "$(squeue -h --jobs="$JOB" -o %i 2>/dev/null)" ]; then
    log "cancelling job $JOB"
    scancel "$JOB"
  fi
  if [ "${KEEP_CLUSTER:-}" != 1 ]; then
    "$REPO/tools/slurm_local.sh" stop
  fi
  if [ "$rc" -eq 0 ] && [ "$STATUS" -eq 0 ] && [ "${KEEP:-}" != 1 ]; then
    rm -rf "$TMP"
  else
    log "kept $TMP (slurm/ gathered, slurm.shards/, local/, logs/)"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

"$REPO/tools/slurm_local.sh" start
export SLURM_CONF=/etc/slurm/slurm.conf

count() { grep -c . <<<"$1" || true; }
plan=$("$SRDQN" sweep "$EXP" --plan --out "$LOCAL") || die "srdqn sweep --plan failed"
nplan=$(count "$plan")
log "plan: $nplan runs in $EXP"
[ "$nplan" -gt 0 ] || die "srdqn sweep --plan lists no runs"

# --- the sweep as a Slurm job array ---------------------------------------------------------
export EXPERIMENT=$EXP OUT SRDQN
export SHARD_ROOT=$OUT.shards
array=()
[ -z "${SHARDS:-}" ] || array=(--array="0-$((SHARDS - 1))")
JOB=$(sbatch --parsable --export=ALL --chdir="$REPO" --output="$LOGS/%A_%a.log" \
  ${array[@]+"${array[@]}"} "$SBATCH_SCRIPT")
JOB=${JOB%%;*}
[[ "$JOB" =~ ^[0-9]+$ ]] || die "sbatch did not return a job id: $JOB"
log "submitted array job $JOB"
t0=$SECONDS
deadline=$((SECONDS + TIMEOUT))
last=
errors=0
while :; do
  if q=$(squeue -h --jobs="$JOB" -o '%t' 2>&1); then
    errors=0
    [ -n "$q" ] || break
    now=$(sort <<<"$q" | uniq -c | awk '{printf "%s%s=%s", sep, $2, $1; sep=" "}')
    if [ "$now" != "$last" ]; then
      log "job $JOB after $((SECONDS - t0))s: $now"
      last=$now
    fi
  elif grep -qi 'invalid job id' <<<"$q"; then
    break # already purged from slurmctld's memory: finished
  else
    errors=$((errors + 1))
    [ "$errors" -lt 25 ] || die "squeue keeps failing: $q"
  fi
  if [ "$SECONDS" -ge "$deadline" ]; then
    die "job $JOB still queued after ${TIMEOUT}s"
  fi
  sleep 1
done
JOB_DONE=$JOB
JOB=
log "job $JOB_DONE left the queue after $((SECONDS - t0))s"

# Every task's log must end with the script's "sweep shard I/N: exit 0".
shopt -s nullglob
logs=("$LOGS/${JOB_DONE}"_*.log)
shopt -u nullglob
[ ${#logs[@]} -gt 0 ] || die "no task logs in $LOGS"
ntasks=${SHARDS:-$(sed -n 's/^#SBATCH --array=0-\([0-9]*\)$/\1/p' "$SBATCH_SCRIPT" | head -n 1)}
[ -n "$ntasks" ] || die "cannot read --array=0-M from $SBATCH_SCRIPT; set SHARDS"
[ -n "${SHARDS:-}" ] || ntasks=$((ntasks + 1))
bad=0
for ((i = 0; i < ntasks; i++)); do
  f=$LOGS/${JOB_DONE}_$i.log
  if [ ! -f "$f" ]; then
    log "task $i: no log $f"
    bad=1
  elif ! tail -n 1 "$f" | grep -q "^sweep shard $i/$ntasks: exit 0,"; then
    log "task $i failed; end of $f:"
    tail -n 15 "$f" | sed 's/^/    /' >&2
    bad=1
  fi
done
[ "$bad" = 0 ] || die "some array tasks failed"
log "all $ntasks tasks exited 0"

# run_dirs ROOT: the run folders (.../seed<N>), relative to ROOT, sorted.
run_dirs() {
  (cd "$1" && find . -type d -regex '.*/seed[0-9]+' -prune -printf '%P\n' | LC_ALL=C sort)
}

# --- gather ----------------------------------------------------------------------------------
mkdir -p "$OUT"
dups=$(for s in "$OUT".shards/*/; do run_dirs "$s"; done | LC_ALL=C sort | uniq -d)
[ -z "$dups" ] || die "run folders written by more than one shard:
$dups"
for s in "$OUT".shards/*/; do
  cp -a "$s". "$OUT"/
done
log "gathered $(run_dirs "$OUT" | grep -c . || true) run folders from $ntasks shards into $OUT"

# --- the same sweep in one local process ----------------------------------------------------
log "running the sweep locally (--jobs 2)"
t1=$SECONDS
"$SRDQN" sweep "$EXP" --out "$LOCAL" --jobs 2 --quiet || die "local sweep failed"
log "local sweep took $((SECONDS - t1))s"

# --- compare ---------------------------------------------------------------------------------
# strip_timing FILE: the CSV without the columns named in TIMING_COLUMNS.
strip_timing() {
  awk -F, -v drop="${TIMING_COLUMNS[*]}" '
    BEGIN { n = split(drop, d, " "); for (i = 1; i <= n; i++) skip[d[i]] = 1 }
    NR == 1 { for (i = 1; i <= NF; i++) keep[i] = !($i in skip) }
    { out = ""; sep = ""
      for (i = 1; i <= NF; i++) if (keep[i]) { out = out sep $i; sep = "," }
      print out }' "$1"
}

failures=0
report() { # report RUN WHAT [DETAILS]
  failures=$((failures + 1))
  if [ "$failures" -le 20 ]; then
    printf '  %s: %s\n' "$1" "$2"
    [ -z "${3:-}" ] || printf '%s\n' "$3" | head -n 6 | sed 's/^/      /'
  fi
}

slurm_runs=$(run_dirs "$OUT")
local_runs=$(run_dirs "$LOCAL")
echo "comparing $(count "$slurm_runs") gathered Slurm runs with $(count "$local_runs") local runs ($nplan planned)"
only_slurm=$(LC_ALL=C comm -23 <(echo "$slurm_runs") <(echo "$local_runs"))
only_local=$(LC_ALL=C comm -13 <(echo "$slurm_runs") <(echo "$local_runs"))
[ -z "$only_slurm" ] || report "run folders only in the Slurm tree" "$(count "$only_slurm")" "$only_slurm"
[ -z "$only_local" ] || report "run folders only in the local tree" "$(count "$only_local")" "$only_local"
[ "$(count "$local_runs")" -eq "$nplan" ] || report "local tree" "$(count "$local_runs") run folders, plan has $nplan"

header=$(head -n 1 "$LOCAL/$(head -n 1 <<<"$local_runs")/episodes.csv" 2>/dev/null || true)
for c in "${TIMING_COLUMNS[@]}"; do
  tr , '\n' <<<"$header" | grep -qx "$c" || log "note: episodes.csv has no column $c (header: $header)"
done

compared=0
while IFS= read -r run; do
  [ -n "$run" ] || continue
  a=$OUT/$run
  b=$LOCAL/$run
  for f in "${RUN_FILES[@]}"; do
    [ -e "$a/$f" ] || report "$run" "missing $f in the Slurm tree"
    [ -e "$b/$f" ] || report "$run" "missing $f in the local tree"
  done
  for f in config.toml model.bin evals.csv; do
    if [ -e "$a/$f" ] && [ -e "$b/$f" ] && ! cmp -s "$a/$f" "$b/$f"; then
      case "$f" in
        *.bin) report "$run" "$f differs" "$(cmp "$a/$f" "$b/$f" 2>&1 || true)" ;;
        *) report "$run" "$f differs" "$(diff "$a/$f" "$b/$f" || true)" ;;
      esac
    fi
  done
  if [ -e "$a/episodes.csv" ] && [ -e "$b/episodes.csv" ] \
    && ! cmp -s <(strip_timing "$a/episodes.csv") <(strip_timing "$b/episodes.csv"); then
    report "$run" "episodes.csv differs (timing columns removed)" \
      "$(diff <(strip_timing "$a/episodes.csv") <(strip_timing "$b/episodes.csv") || true)"
  fi
  compared=$((compared + 1))
done < <(LC_ALL=C comm -12 <(echo "$slurm_runs") <(echo "$local_runs"))

if [ "$failures" -gt 0 ]; then
  [ "$failures" -le 20 ] || echo "  ... $((failures - 20)) more differences"
  echo "FAIL: $failures differences between the Slurm sweep (job $JOB_DONE, $ntasks shards) and the local sweep"
  exit 1
fi
STATUS=0
echo "OK: $compared runs identical (config.toml, model.bin, evals.csv, episodes.csv without ${TIMING_COLUMNS[*]}) between $ntasks Slurm shards and the local sweep"
