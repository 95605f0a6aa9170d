#!/usr/bin/env bash
# srdqn-asp against clingo 5.8.3 (Python API, fresh and reused-with-externals), in one run on
# the same DoorKey fact sets (crates/asp/tests/data/doorkey_facts.txt, 10-20 facts each).
# Usage: bench/asp_vs_clingo.sh [CLINGO_ROUNDS] [OUR_ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
venv=bench/.venv-clingo
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -c 'import clingo, sys; sys.exit(clingo.__version__ != "5.8.3")' 2>/dev/null \
  || "$venv/bin/pip" install --quiet clingo==5.8.3

facts=crates/asp/tests/data/doorkey_facts.txt
cargo build --release --quiet -p srdqn-asp --example doorkey_queries
ours=$(target/release/examples/doorkey_queries "$facts" "${2:-200}")
theirs=$("$venv/bin/python" bench/asp_vs_clingo.py "${1:-3}")
echo "srdqn-asp: $ours"
echo "clingo:    $(echo "$theirs" | tr '\n' ' ')"
ns=$(echo "$ours" | sed -E 's/.*median_ns_per_query=([0-9.]+).*/\1/')
fresh=$(echo "$theirs" | sed -nE 's/fresh_median_us=([0-9.]+)/\1/p')
reused=$(echo "$theirs" | sed -nE 's/reused_median_us=([0-9.]+)/\1/p')
awk -v ns="$ns" -v f="$fresh" -v r="$reused" 'BEGIN {
  printf "median per query: srdqn-asp %.3f us | clingo fresh %.1f us | clingo reused+externals %.1f us\n", ns/1000, f, r
  printf "srdqn-asp is %.0fx faster than clingo fresh, %.0fx faster than clingo reused+externals\n", f*1000/ns, r*1000/ns
}'
