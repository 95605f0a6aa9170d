#!/usr/bin/env bash
# DQN training throughput, Stable-Baselines3 2.9.2 (one torch thread) and srdqn (one thread),
# same settings (configs/bench_doorkey8_dqn.toml), one after the other in one run; prints both
# and the ratio. Usage: bench/dqn_vs_sb3.sh [SEEDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-3}
bench/sb3_setup.sh >/dev/null
cargo build -q --release -p srdqn
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
sb3=(); ours=()
for seed in $(seq 0 $((seeds - 1))); do
  s=$(OMP_NUM_THREADS=1 bench/.venv-sb3/bin/python bench/sb3_dqn.py --size 8 --steps 50000 --seed "$seed" | awk '/steps_per_second/ {print $2}')
  out=$(mktemp -d)
  ./target/release/srdqn train --config configs/bench_doorkey8_dqn.toml --seed "$seed" --out "$out" --quiet >/dev/null
  o=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps_per_second'])" "$out/summary.json")
  rm -rf "$out"
  echo "seed $seed: SB3 $s steps/s, srdqn $o steps/s"
  sb3+=("$s"); ours+=("$o")
done
python3 - "${sb3[*]}" "${ours[*]}" <<'PY'
import statistics, sys
sb3 = [float(x) for x in sys.argv[1].split()]
ours = [float(x) for x in sys.argv[2].split()]
m_s, m_o = statistics.median(sb3), statistics.median(ours)
print(f"median: SB3 {m_s:,.0f} steps/s, srdqn {m_o:,.0f} steps/s, ratio {m_o / m_s:.1f}x")
PY
