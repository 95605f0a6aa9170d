#!/usr/bin/env bash
# The symbolic overhead on DoorKey-8x8 with 2 keys, measured inside
# each run by `srdqn overhead`: DQN with the advisor in `observe` mode (consulted, never acted
# on, so the agent takes the same steps either way), the advisor asked in alternate blocks of
# 2000 steps and idle in the others, every block timed. Per seed: the overhead
# exp(mean ln(advised block / idle block)) − 1 with its standard error over the block pairs,
# and the advisor's own time per step (sampled in the loop, the clock's cost subtracted).
# Then the mean over seeds with its standard error.
# Usage: bench/srdqn_overhead.sh [SEEDS] [STEPS]   (defaults 5 and the config's 2,000,000:
# ~35 s per seed here)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-5}
steps=${2:-2000000}
cargo build -q --release -p srdqn
tmp=$(mktemp)
for seed in $(seq 0 $((seeds - 1))); do
  ./target/release/srdqn overhead --config configs/doorkey8_2keys_srdqn.toml --seed "$seed" \
    --set "budget.total_timesteps=$steps" --json 2>/dev/null >>"$tmp"
done
python3 - "$tmp" <<'PY'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
print(f"machine: {runs[0]['machine']}; {runs[0]['config']}, blocks of {runs[0]['block']} steps")
for r in runs:
    print(f"seed {r['seed']}: overhead {100 * r['overhead']:+.2f}% ± {100 * r['overhead_standard_error']:.2f}% "
          f"({r['pairs']} pairs), DQN {r['dqn_us_per_step']:.2f} µs/step, "
          f"advisor {r['advisor_ns_per_step']:.0f} ns/step ({100 * r['advisor_share_of_dqn_step']:.2f}%)")
o = [100 * r["overhead"] for r in runs]
a = [r["advisor_ns_per_step"] for r in runs]
se = statistics.stdev(o) / len(o) ** 0.5 if len(o) > 1 else float("nan")
print(f"symbolic overhead, mean over {len(o)} seeds: {statistics.mean(o):+.2f}% ± {se:.2f}% "
      f"(standard error); advisor's own time {statistics.mean(a):.0f} ns per step")
PY
rm -f "$tmp"
