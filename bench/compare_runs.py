"""Compares groups of runs: greedy-evaluation curves (mean ± std over seeds), final greedy
returns per seed, training throughput and advisor time. Usage:
compare_runs.py DIR GROUP_A GROUP_B SEEDS   (runs are DIR/GROUP-seedN/)"""
import csv
import json
import statistics
import sys

out, a, b, seeds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])


def load(group):
    runs = []
    for s in range(seeds):
        d = f"{out}/{group}-seed{s}"
        evals = {int(r["step"]): float(r["mean_return"]) for r in csv.DictReader(open(f"{d}/evals.csv"))}
        summary = json.load(open(f"{d}/summary.json"))
        rows = list(csv.DictReader(open(f"{d}/episodes.csv")))
        advisor_ms = sum(float(r.get("advisor_ms") or 0) for r in rows)
        runs.append((evals, summary, advisor_ms))
    return runs


groups = {a: load(a), b: load(b)}
steps = sorted(set.intersection(*(set(r[0]) for g in groups.values() for r in g)))
print(f"greedy mean return (mean ± std over {seeds} seeds)")
print(f"{'step':>9}  {a:>15}  {b:>15}")
for s in steps:
    cells = []
    for g in (a, b):
        v = [r[0][s] for r in groups[g]]
        cells.append(f"{statistics.mean(v):.3f} ± {statistics.pstdev(v):.3f}")
    print(f"{s:>9}  {cells[0]:>15}  {cells[1]:>15}")
for g in (a, b):
    finals = [r[0][max(r[0])] for r in groups[g]]
    sps = [r[1]["steps_per_second"] for r in groups[g]]
    adv = [r[2] / 1000 / r[1]["seconds"] for r in groups[g]]
    print(f"{g}: final per seed {', '.join(f'{v:.3f}' for v in finals)}; "
          f"mean {statistics.mean(finals):.3f}; median throughput {statistics.median(sps):,.0f} steps/s; "
          f"advisor {100 * statistics.mean(adv):.2f}% of run time")
