"""Summarises runs/parity/: greedy-evaluation curves of SB3 and srdqn (mean over seeds) and the
final returns per seed. Usage: parity_report.py DIR SEEDS"""
import csv
import statistics
import sys

out, seeds = sys.argv[1], int(sys.argv[2])


def evals(path, ret="mean_return"):
    with open(path) as f:
        return {int(r["step"]): float(r[ret]) for r in csv.DictReader(f)}


def table(name, runs):
    steps = sorted(set.intersection(*(set(r) for r in runs)))
    print(f"{name}: greedy mean return over {len(runs)} seeds (mean ± std across seeds)")
    for s in steps:
        vals = [r[s] for r in runs]
        print(f"  {s:>7}: {statistics.mean(vals):.3f} ± {statistics.pstdev(vals):.3f}")
    finals = [r[max(r)] for r in runs]
    print(f"  final per seed: {', '.join(f'{v:.3f}' for v in finals)}")
    return finals


sb3 = [evals(f"{out}/sb3-doorkey5-seed{s}.csv") for s in range(seeds)]
ours = [evals(f"{out}/doorkey5/srdqn_dqn/seed{s}/evals.csv") for s in range(seeds)]
office = [evals(f"{out}/officeworld/tuned/seed{s}/evals.csv") for s in range(seeds)]
f_sb3 = table("SB3 2.9.2 DQN, DoorKey-5x5", sb3)
f_ours = table("srdqn DQN, DoorKey-5x5", ours)
lo, hi = min(f_sb3), max(f_sb3)
print(f"srdqn final mean {statistics.mean(f_ours):.3f} vs SB3 {statistics.mean(f_sb3):.3f}; "
      f"SB3 seed range [{lo:.3f}, {hi:.3f}]: "
      f"{'within' if lo <= statistics.mean(f_ours) <= hi else 'outside'}")
f_office = table("srdqn DQN, OfficeWorld DeliverCoffee", office)
print(f"OfficeWorld seeds with final greedy return >= 0.8: {sum(v >= 0.8 for v in f_office)}/{seeds}")
