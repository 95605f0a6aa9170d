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
        # Training curve: mean discounted and undiscounted return per tenth of the run.
        total = summary["steps"]
        tenths = []
        for k in range(10):
            part = [r for r in rows if total * k / 10 < int(r["step"]) <= total * (k + 1) / 10]
            tenths.append((statistics.mean(float(r["discounted_return"]) for r in part) if part else 0.0,
                           statistics.mean(float(r["return"]) for r in part) if part else 0.0))
        runs.append((evals, summary, advisor_ms, tenths))
    return runs


groups = {a: load(a), b: load(b)}
print(f"training episodes, mean discounted return / return per tenth of the run (mean over {seeds} seeds)")
print(f"{'tenth':>5}  {a:>17}  {b:>17}")
for k in range(10):
    cells = []
    for g in (a, b):
        d = statistics.mean(r[3][k][0] for r in groups[g])
        u = statistics.mean(r[3][k][1] for r in groups[g])
        cells.append(f"{d:.3f} / {u:.3f}")
    print(f"{k + 1:>5}  {cells[0]:>17}  {cells[1]:>17}")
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
