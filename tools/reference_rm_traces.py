#!/usr/bin/env python3
"""Records reward-machine traces of the reference implementation for crates/rm's tests.

Usage: tools/reference_rm_traces.py REFERENCE_CHECKOUT > crates/rm/tests/data/reference_traces.txt

REFERENCE_CHECKOUT is a checkout of RodrigoToroIcarte/reward_machines (commit 3116c2f). For
each OfficeWorld machine office/t1..t4 it steps the reference's own RewardMachine on 100
random label sequences (one letter of the paper map's cells, or none, per step; Python's
random.Random(n) for machine t<n>), with shaping on (add_reward_shaping(gamma=0.95,
rs_gamma=0.9)), until the machine ends or 40 steps pass, and prints one line per step:

    t<N> <episode> <step> <label or -> <state before> <state after, -1 when ended> <reward> <done>

The reward is the reference's `step(..., add_rs=True, env_done=False)`: the machine's reward
plus γ·Φ(u′) − Φ(u), with repr() precision. Only the pure-Python reward-machine module is
imported.
"""
import os
import random
import sys

root = os.path.join(sys.argv[1], "reward_machines")
sys.path.insert(0, root)
from reward_machines.reward_machine import RewardMachine  # noqa: E402

ALPHABET = ["", "a", "b", "c", "d", "e", "f", "g", "n"]
# Plants end an episode at once: draw them rarely, so that traces reach the goal too.
WEIGHTS = [6, 2, 2, 2, 2, 2, 2, 2, 0.3]

print("# task episode step label from to reward done (RodrigoToroIcarte/reward_machines, gamma 0.95, rs_gamma 0.9)")
for n in range(1, 5):
    path = os.path.join(root, "envs", "grids", "reward_machines", "office", f"t{n}.txt")
    rm = RewardMachine(path)
    rm.add_reward_shaping(0.95, 0.9)
    rng = random.Random(n)
    for episode in range(100):
        u = rm.reset()
        for step in range(40):
            label = rng.choices(ALPHABET, WEIGHTS)[0]
            u2, reward, done = rm.step(u, label, None, add_rs=True, env_done=False)
            print(f"t{n} {episode} {step} {label or '-'} {u} {u2} {reward!r} {int(done)}")
            if done:
                break
            u = u2
