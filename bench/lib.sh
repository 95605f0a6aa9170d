# Helpers shared by the speed scripts under bench/ (source it: `. bench/lib.sh`).

# The A/B scripts' default run: the reproduction's SR-DQN on DoorKey-8x8 with 4 keys, 1M steps.
AB_DEFAULT_ARGS=(--config configs/paper/doorkey.toml --set env.keys=4 --set advisor.mode=both
                 --set advisor.rho=0.8 --set budget.total_timesteps=1000000)

# Steps per second of a finished run folder (summary.json: training time only).
sps() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps_per_second'])" "$1/summary.json"; }

# Reads lines "round R VARIANT STEPS_PER_SECOND" from FILE and prints each variant's mean (min,
# max, count) and its time per env step relative to variant BASE: (1/sps) / (1/sps_BASE) − 1.
#   variant_means FILE BASE
variant_means() {
  python3 - "$1" "$2" <<'PY'
import sys, statistics as st
rows = [l.split() for l in open(sys.argv[1])]
base = sys.argv[2]
by = {}
for _, _, v, sps in rows:
    by.setdefault(v, []).append(float(sps))
mean = {v: st.mean(x) for v, x in by.items()}
width = max(len(v) for v in by)
for v, x in by.items():
    rel = "" if v == base else f"  {100 * (mean[base] / mean[v] - 1):+6.1f}% time per env step vs {base}"
    print(f"{v:{width}s} {mean[v]:9.0f} steps/s (min {min(x):.0f}, max {max(x):.0f}, n {len(x)}){rel}")
PY
}
