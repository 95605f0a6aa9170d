#!/usr/bin/env bash
# How well trained networks do on their own: every run folder under the given roots (a folder
# with config.toml and model.bin) is evaluated by `srdqn eval` greedily (ε = 0: success, loops,
# Q-value spread) and ε-greedily (ε = 0.05), on the same layouts, network alone (no advice).
#
#   bench/greedy_diagnosis.sh [--episodes 100] [--out diagnosis.csv] ROOT...
#
# Writes one CSV row per run folder: the folder, then for ε = 0 the success rate, mean return,
# looped episodes, looped failures, loops closing where the rules advised (None for RM-DQN)
# and mean max-min Q spread, then the ε = 0.05 success rate and mean return, and last where
# the greedy loops closed (`srdqn eval`'s stage line, e.g. "12 carrying nothing, door locked;
# 3 carrying a key not the door's, door locked"). Needs target/release/srdqn (or
# SRDQN=path).
set -euo pipefail
cd "$(dirname "$0")/.."
srdqn=${SRDQN:-target/release/srdqn}
episodes=100
out=/dev/stdout
roots=()
while [ $# -gt 0 ]; do
    case "$1" in
        --episodes) episodes=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        -h|--help) sed -n 2,10p "$0"; exit 0 ;;
        *) roots+=("$1"); shift ;;
    esac
done
[ ${#roots[@]} -gt 0 ] || { echo "usage: $0 [--episodes N] [--out FILE] ROOT..." >&2; exit 2; }
[ -x "$srdqn" ] || { echo "$srdqn not found: cargo build --release" >&2; exit 2; }
field() { python3 -c "import json,sys; d=json.loads(sys.argv[1]); print(d[sys.argv[2]])" "$1" "$2"; }
# The loops by state, most first, as one quoted CSV cell.
states() { python3 -c "
import json, sys
d = json.loads(sys.argv[1]).get('looped_by_state') or {}
cell = '; '.join(f'{n} {s}' for s, n in sorted(d.items(), key=lambda kv: (-kv[1], kv[0])))
print('\"' + cell.replace('\"', '\"\"') + '\"')" "$1"; }
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
echo "run,greedy_success,greedy_return,looped,looped_failures,looped_where_advised,q_spread,eps005_success,eps005_return,loop_states" > "$tmp"
find "${roots[@]}" -name model.bin -printf '%h\n' | sort | while read -r dir; do
    [ -f "$dir/config.toml" ] || continue
    g=$("$srdqn" eval --checkpoint "$dir" --episodes "$episodes" --eval-epsilon 0 --quiet --json)
    e=$("$srdqn" eval --checkpoint "$dir" --episodes "$episodes" --eval-epsilon 0.05 --quiet --json)
    echo "\"$dir\",$(field "$g" success_rate),$(field "$g" mean_return),$(field "$g" looped),$(field "$g" looped_failures),$(field "$g" looped_where_advised),$(field "$g" mean_q_spread),$(field "$e" success_rate),$(field "$e" mean_return),$(states "$g")" >> "$tmp"
done
cat "$tmp" > "$out"
