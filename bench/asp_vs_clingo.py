#!/usr/bin/env python3
"""Per-query cost of clingo 5.8.3 (Python API) on the DoorKey policy + action map, on the
fact sets of crates/asp/tests/data/doorkey_facts.txt, two ways:

  fresh   a new Control per query: add rules and facts, ground, solve, read do/1
  reused  one Control grounded once with every possible input atom as #external;
          per query only the externals that change are assigned (this query's true,
          the previous query's others false),
          then solve and read do/1

Prints `fresh_median_us=...` and `reused_median_us=...` (medians over all queries of all
rounds). Run through bench/asp_vs_clingo.sh, which also times srdqn-asp on the same sets.
"""
import os
import statistics
import sys
import time

import clingo

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def fact_sets(path):
    sets = []
    with open(path) as f:
        lines = f.read().split("\n")
    for i, l in enumerate(lines):
        if l.startswith("%%% case"):
            sets.append(lines[i + 1])
    return sets


def actions(model_syms):
    return [s for s in model_syms if s.name == "do"]


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    rules = "".join(open(os.path.join(ROOT, "rules/doorkey", f)).read() for f in ["policy.lp", "action_map.lp"])
    sets = fact_sets(os.path.join(ROOT, "crates/asp/tests/data/doorkey_facts.txt"))
    parsed = [[clingo.parse_term(a.strip()) for a in s.split(".") if a.strip()] for s in sets]

    fresh = []
    for _ in range(rounds):
        for s in sets:
            t = time.perf_counter()
            ctl = clingo.Control(["--warn=none"])
            ctl.add("base", [], rules + s)
            ctl.ground([("base", [])])
            out = []
            ctl.solve(on_model=lambda m: out.extend(actions(m.symbols(shown=True))))
            fresh.append(time.perf_counter() - t)

    universe = sorted({a for p in parsed for a in p})
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], rules + "".join(f"#external {a}." for a in universe))
    ctl.ground([("base", [])])
    reused = []
    previous = set()
    for _ in range(rounds):
        for p in parsed:
            t = time.perf_counter()
            now = set(p)
            for a in previous - now:
                ctl.assign_external(a, False)
            for a in now - previous:
                ctl.assign_external(a, True)
            previous = now
            out = []
            ctl.solve(on_model=lambda m: out.extend(actions(m.symbols(shown=True))))
            reused.append(time.perf_counter() - t)

    print(f"queries={len(sets)} rounds={rounds}")
    print(f"fresh_median_us={statistics.median(fresh) * 1e6:.1f}")
    print(f"reused_median_us={statistics.median(reused) * 1e6:.1f}")


if __name__ == "__main__":
    main()
