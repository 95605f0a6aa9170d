#!/usr/bin/env python3
"""Records the reference implementation's shaping potentials for crates/rm's tests.

Usage: tools/reference_potentials.py REFERENCE_CHECKOUT > crates/rm/tests/data/reference_potentials.txt

REFERENCE_CHECKOUT is a checkout of RodrigoToroIcarte/reward_machines (commit 3116c2f). For
each OfficeWorld machine office/t1..t4 and each rs_gamma, it runs the reference's own
RewardMachine(file).add_reward_shaping(gamma, rs_gamma) (value iteration, Φ = −V) and prints
one line per non-terminal state: `t<N> <rs_gamma> <state number> <potential>`, the potential
with repr() precision. Only the reference's pure-Python reward-machine module is imported.
"""
import os
import sys

root = os.path.join(sys.argv[1], "reward_machines")
sys.path.insert(0, root)
from reward_machines.reward_machine import RewardMachine  # noqa: E402

print("# task rs_gamma state potential (RodrigoToroIcarte/reward_machines, value_iteration)")
for n in range(1, 5):
    path = os.path.join(root, "envs", "grids", "reward_machines", "office", f"t{n}.txt")
    for rs_gamma in (0.5, 0.9, 0.99):
        rm = RewardMachine(path)
        rm.add_reward_shaping(0.9, rs_gamma)
        for u in sorted(rm.get_states()):
            print(f"t{n} {rs_gamma} {u} {rm.potentials[u]!r}")
