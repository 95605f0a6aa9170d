"""Advisor statistics of a run folder's episodes.csv: advisor time per env step, share of
steps with advice, share of steps that followed it. Usage: advice_stats.py RUN_DIR..."""
import csv
import sys

for run in sys.argv[1:]:
    rows = list(csv.DictReader(open(f"{run}/episodes.csv")))
    steps = sum(int(r["length"]) for r in rows)
    ms = sum(float(r["advisor_ms"]) for r in rows)
    advised = sum(float(r["advised_share"]) * int(r["length"]) for r in rows) / max(steps, 1)
    followed = sum(float(r["followed_share"]) * int(r["length"]) for r in rows) / max(steps, 1)
    wall = float(rows[-1]["wall_time"]) if rows else 0.0
    print(f"{run}: {steps} steps in episodes, advisor {ms * 1e6 / max(steps, 1):.0f} ns/step "
          f"({ms / 1000:.2f} s, {100 * ms / 1000 / max(wall, 1e-9):.2f}% of wall time), "
          f"advised {advised:.3f}, followed {followed:.3f}")
