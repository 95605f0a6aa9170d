#!/usr/bin/env python3
"""Whether two trees of archived runs (`srdqn report --archive DIR`) hold the same runs with
the same results: every run folder found in both must have an identical `config.toml` and
`evals.csv`, a `summary.json` equal but for its timing fields, and a condensed
`episodes.csv` equal but for its timing column (`advisor_ms`). A run is a pure function of
its config and seed, so two reproductions (in different sittings, or on different machines)
agree here run for run.

    tools/compare_archives.py results/paper/runs OTHER/runs
    tools/compare_archives.py --learning results/paper/runs OTHER/runs

`--learning` compares what the runs learned across versions of srdqn: `episodes.csv` and
`evals.csv` on the columns both files have (timing columns aside), nothing else (a later
version writes `config.toml` in another form and adds columns).

Prints one line per differing run and a total; exit 0 when every common run agrees, 1
otherwise (2 when the trees share no run).
"""
import json
import os
import sys

TIMING_SUMMARY = {"seconds", "steps_per_second", "wall_seconds"}
TIMING_COLUMNS = {"advisor_ms", "wall_time"}


def runs(root):
    out = set()
    for dirpath, _, files in os.walk(root):
        if "summary.json" in files:
            out.add(os.path.relpath(dirpath, root))
    return out


def table(path):
    with open(path) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    keep = [i for i, h in enumerate(header) if h not in TIMING_COLUMNS]
    return [[row.split(",")[i] for i in keep] for row in lines]


def common_columns(path_a, path_b):
    """Both tables on the columns both have (timing columns aside), in the first's order."""
    with open(path_a) as f:
        lines_a = f.read().splitlines()
    with open(path_b) as f:
        lines_b = f.read().splitlines()
    ha, hb = lines_a[0].split(","), lines_b[0].split(",")
    shared = [h for h in ha if h in hb and h not in TIMING_COLUMNS]
    ia, ib = [ha.index(h) for h in shared], [hb.index(h) for h in shared]
    rows_a = [[r.split(",")[i] for i in ia] for r in lines_a[1:]]
    rows_b = [[r.split(",")[i] for i in ib] for r in lines_b[1:]]
    return rows_a, rows_b


def learning_differences(a, b):
    out = []
    for name in ("evals.csv", "episodes.csv"):
        ta, tb = common_columns(os.path.join(a, name), os.path.join(b, name))
        if ta != tb:
            out.append(name)
    return out


def differences(a, b):
    out = []
    for name in ("config.toml", "evals.csv"):
        if open(os.path.join(a, name), "rb").read() != open(os.path.join(b, name), "rb").read():
            out.append(name)
    sa = json.load(open(os.path.join(a, "summary.json")))
    sb = json.load(open(os.path.join(b, "summary.json")))
    keys = (set(sa) | set(sb)) - TIMING_SUMMARY
    bad = sorted(k for k in keys if sa.get(k) != sb.get(k))
    if bad:
        out.append("summary.json: " + ", ".join(bad))
    if table(os.path.join(a, "episodes.csv")) != table(os.path.join(b, "episodes.csv")):
        out.append("episodes.csv")
    return out


def main():
    args = sys.argv[1:]
    learning = "--learning" in args
    args = [a for a in args if a != "--learning"]
    if len(args) != 2:
        sys.exit(__doc__)
    left, right = args
    compare = learning_differences if learning else differences
    ra, rb = runs(left), runs(right)
    common = sorted(ra & rb)
    if not common:
        print(f"no run in both {left} and {right}")
        return 2
    differing = 0
    for run in common:
        d = compare(os.path.join(left, run), os.path.join(right, run))
        if d:
            differing += 1
            print(f"{run}: {'; '.join(d)}")
    print(
        f"{len(common)} runs in both: {len(common) - differing} identical, {differing} differ"
        f" ({len(ra - rb)} only in {left}, {len(rb - ra)} only in {right})"
    )
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
