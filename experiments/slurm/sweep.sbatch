#!/bin/bash
# One shard of an `srdqn sweep` per Slurm array task.
#
# Task I of an N-task array (--array=0-(N-1)) runs
#   srdqn sweep "$EXPERIMENT" --out "$OUT" --shard I/N --jobs 1 --quiet
# i.e. a deterministic 1/N share of the experiment's runs (every N-th, from the I-th), one run
# at a time on one CPU. Shards are disjoint and together complete, and a run folder
# (OUT/<variant>/[<axis values>/]seed<N>/) does not depend on the shard that wrote it, so all
# shards writing into one OUT on a shared filesystem give exactly the tree of a single
# `srdqn sweep EXPERIMENT --out OUT` (each run folder is locked by its writer; a complete run is
# skipped and a checkpointed one resumed, so resubmitting after a failure redoes only the rest).
#
# Submit from the repository root (relative paths are taken from the submission directory),
# after `cargo build --release -p srdqn` on a machine with the nodes' OS:
#
#   sbatch --export=ALL,EXPERIMENT=experiments/my_sweep.toml,OUT=runs/my_sweep \
#       experiments/slurm/sweep.sbatch
#   sbatch --array=0-15 --export=ALL,EXPERIMENT=...,OUT=... experiments/slurm/sweep.sbatch  # 16 shards
#
#   Check what will run first:  target/release/srdqn sweep experiments/my_sweep.toml --plan
#   Watch:                      squeue -u "$USER";  tail slurm-sweep-<jobid>_<task>.log
#   Each task's log ends with "sweep shard I/N: exit S"; S=0 iff every run of the shard finished
#   (a failed run's error is in its folder's run.log).
#
# Gather. With a shared OUT there is nothing to gather. When the shards cannot share a folder
# (node-local disks, or several clusters), give each its own with SHARD_ROOT, then copy the
# shards' trees into one once all tasks have ended (rsync -a "$s" runs/my_sweep/ works too):
#
#   sbatch --export=ALL,EXPERIMENT=experiments/my_sweep.toml,SHARD_ROOT=runs/my_sweep.shards \
#       experiments/slurm/sweep.sbatch
#   mkdir -p runs/my_sweep && for s in runs/my_sweep.shards/*/; do cp -a "$s". runs/my_sweep/; done
#
# Environment (pass with --export=ALL,NAME=value,... or export before sbatch):
#   EXPERIMENT  experiment file (required)
#   OUT         output folder (default: the experiment's `out`, itself runs/<file name>)
#   SHARD_ROOT  if set, task I writes to SHARD_ROOT/I instead of OUT (to gather later)
#   SRDQN       the srdqn binary (default: target/release/srdqn in the submission directory,
#               else `srdqn` on PATH)
#
# Options below are defaults; any sbatch command-line option overrides them. `##SBATCH` lines
# are comments: enable those your cluster requires (time limit, memory, account, partition).
#SBATCH --job-name=srdqn-sweep
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-sweep-%A_%a.log
##SBATCH --time=04:00:00
##SBATCH --mem-per-cpu=2G
##SBATCH --partition=<partition>
##SBATCH --account=<account>
set -euo pipefail

cd "${SLURM_SUBMIT_DIR:-.}"

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "sweep.sbatch: not an array task (submit with sbatch; the script sets --array=0-3)" >&2
  exit 2
fi
# Shard I/N needs the task IDs to be exactly 0..N-1.
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] \
  || [ "${SLURM_ARRAY_TASK_MAX:-}" != "$((SLURM_ARRAY_TASK_COUNT - 1))" ]; then
  echo "sweep.sbatch: --array must be 0-(N-1) (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}," \
    "$SLURM_ARRAY_TASK_COUNT tasks)" >&2
  exit 2
fi
if [ -z "${EXPERIMENT:-}" ]; then
  echo "sweep.sbatch: set EXPERIMENT (sbatch --export=ALL,EXPERIMENT=FILE.toml,OUT=DIR ...)" >&2
  exit 2
fi
[ -r "$EXPERIMENT" ] || { echo "sweep.sbatch: cannot read EXPERIMENT=$EXPERIMENT" >&2; exit 2; }
if [ -z "${SRDQN:-}" ]; then
  if [ -x target/release/srdqn ]; then SRDQN=target/release/srdqn; else SRDQN=srdqn; fi
fi
command -v "$SRDQN" >/dev/null 2>&1 || [ -x "$SRDQN" ] || {
  echo "sweep.sbatch: no srdqn binary at SRDQN=$SRDQN (cargo build --release -p srdqn)" >&2
  exit 2
}

shard="$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
out=()
dest="the experiment's out"
if [ -n "${SHARD_ROOT:-}" ]; then
  dest=$SHARD_ROOT/$SLURM_ARRAY_TASK_ID
  out=(--out "$dest")
elif [ -n "${OUT:-}" ]; then
  dest=$OUT
  out=(--out "$dest")
fi
echo "sweep shard $shard: job ${SLURM_ARRAY_JOB_ID:-?}_$SLURM_ARRAY_TASK_ID on $(hostname -s)," \
  "$EXPERIMENT -> $dest, $(date -Is)"
status=0
"$SRDQN" sweep "$EXPERIMENT" ${out[@]+"${out[@]}"} --shard "$shard" --jobs 1 --quiet || status=$?
echo "sweep shard $shard: exit $status, $(date -Is)"
exit "$status"
