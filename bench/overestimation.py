#!/usr/bin/env python3
"""Overestimation of a run's Q-values, from its episodes.csv alone.

    bench/overestimation.py [--gamma 0.95] RUN_FOLDER...

For the training episodes of the last tenth of each run: the mean over episodes of
`mean_max_q` (max_a Q(s_t, a) averaged over the episode's greedy steps) against the mean
over episodes of the return-to-go averaged over the episode's steps (for a DoorKey or
OfficeWorld episode whose only reward R comes at its last step of L:
R·(1 − γ^L) / (L·(1 − γ)); 0 if it failed). The second is what the behaviour (with its
exploration) earned; an optimal value may lie above it, so a ratio near 1 says there is
little overestimation, far above 1 much.
"""
import argparse
import csv
import os

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--gamma", type=float, default=0.95)
parser.add_argument("runs", nargs="+")
args = parser.parse_args()
g = args.gamma
print("run,mean_max_q,mean_return_to_go,ratio")
for run in args.runs:
    rows = list(csv.DictReader(open(os.path.join(run, "episodes.csv"))))
    total = int(rows[-1]["step"])
    last = [r for r in rows if int(r["step"]) > 0.9 * total and r["mean_max_q"]]
    q = sum(float(r["mean_max_q"]) for r in last) / len(last)
    togo = 0.0
    for r in last:
        ret, length = float(r["return"]), int(r["length"])
        togo += ret * (1 - g**length) / (length * (1 - g)) if ret > 0 else 0.0
    togo /= len(last)
    print(f'"{run}",{q:.4f},{togo:.4f},{q / max(togo, 1e-9):.3f}')
