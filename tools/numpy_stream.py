"""NumPy's default generator on a few seeds, for the bit-for-bit test of our own
(`crates/env/src/np_random.rs`): the SeedSequence words, raw 64-bit outputs, and bounded
draws of the ranges MiniGrid asks for, in one stream (so the saved 32-bit half carries over).
Run with numpy 2.x: python tools/numpy_stream.py > crates/env/tests/data/numpy_stream.json
"""
import json
import sys

import numpy as np

SEEDS = [0, 1, 2, 3, 42, 1000, 2**32 - 1, 2**32, 2**40 + 7, 2**64 + 3, 2**70]
# Ranges of MiniGrid's draws (rooms of 6 and 3, headings, colours, booleans), one that
# consumes nothing (a single value), and wide ones that reject more often.
RANGES = [(0, 6), (1, 5), (0, 4), (5, 11), (0, 2), (0, 1), (3, 4), (0, 1000), (0, 2**31),
          (7, 8), (0, 3)] * 3


def main():
    cases = []
    for seed in SEEDS:
        g = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
        raw = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
        cases.append({
            "seed": str(seed),
            "state_u32": np.random.SeedSequence(seed).generate_state(8, np.uint32).tolist(),
            "raw64": [int(raw.bit_generator.random_raw()) for _ in range(4)],
            "draws": [[lo, hi, int(g.integers(lo, hi))] for lo, hi in RANGES],
        })
    json.dump({"numpy": np.__version__, "cases": cases}, sys.stdout, indent=1)


if __name__ == "__main__":
    main()
