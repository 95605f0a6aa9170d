"""MiniGrid's layouts, seed for seed: the fixture `crates/env/tests/data/minigrid_layouts.jsonl.gz`
of `srdqn_env::family` and of one-key `srdqn_env::DoorKey` with MiniGrid's layouts.

For each id below and each seed 0..N-1 it calls `env.reset(seed=seed)` on `gym.make(id)` and
records the initial world, one JSON object a line (gzip, no timestamp, so the output is a pure
function of the versions). Then, for seeds 0..C-1, `env.reset(seed=seed)` followed by three
`env.reset()` (no seed: the random stream goes on), recording the layouts of those three. Fields:

    env        the MiniGrid id
    seed       the reset seed
    continued  only on the lines of unseeded resets: k for the k-th `env.reset()` after
               `env.reset(seed=seed)`
    width, height
    grid       the full grid, row-major (y outer, x inner), each cell as three decimal digits
               "object colour state" in MiniGrid's codes (all below 10); empty is "100"; the
               agent is not in it
    contains   [[x, y, object, colour], ...]: what each box that holds something holds
    agent      [x, y, dir]
    mission    MiniGrid's mission string
    target     [x, y] of `env.obj` (`env.door` for Unlock), found by identity; null for DoorKey

Run as (from the repository root; the project's venv has minigrid 3.2.0, gymnasium 1.4.0,
numpy 2.4.6; about a minute):

    /work/main/crates/py/.venv/bin/python tools/minigrid_layouts.py --seeds 1000 --continued 20 \
        --out crates/env/tests/data/minigrid_layouts.jsonl.gz
"""
import argparse
import gzip
import json
import sys

import gymnasium as gym
import minigrid  # noqa: F401  (registers the MiniGrid ids)
from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

FAMILY = [
    "MiniGrid-Unlock-v0",
    "MiniGrid-UnlockPickup-v0",
    "MiniGrid-BlockedUnlockPickup-v0",
    "MiniGrid-KeyCorridorS3R1-v0",
    "MiniGrid-KeyCorridorS3R2-v0",
    "MiniGrid-KeyCorridorS3R3-v0",
    "MiniGrid-KeyCorridorS4R3-v0",
    "MiniGrid-KeyCorridorS5R3-v0",
    "MiniGrid-KeyCorridorS6R3-v0",
    "MiniGrid-ObstructedMaze-1Dl-v0",
    "MiniGrid-ObstructedMaze-1Dlh-v0",
    "MiniGrid-ObstructedMaze-1Dlhb-v0",
]
DOORKEY = [
    "MiniGrid-DoorKey-5x5-v0",
    "MiniGrid-DoorKey-6x6-v0",
    "MiniGrid-DoorKey-8x8-v0",
    "MiniGrid-DoorKey-16x16-v0",
]


def record(env_id, seed, env, continued=0):
    u = env.unwrapped
    if continued == 0:
        env.reset(seed=seed)
    else:
        env.reset()
    grid = u.grid
    cells = []
    contains = []
    target_obj = getattr(u, "door", None) if env_id == "MiniGrid-Unlock-v0" else getattr(u, "obj", None)
    if env_id in DOORKEY:
        target_obj = None
    target = None
    for y in range(grid.height):
        for x in range(grid.width):
            v = grid.get(x, y)
            if v is None:
                cells.append("100")
                continue
            code = v.encode()
            assert all(0 <= c < 10 for c in code), code
            cells.append("%d%d%d" % code)
            if v.type == "box" and v.contains is not None:
                contains.append([x, y, OBJECT_TO_IDX[v.contains.type], COLOR_TO_IDX[v.contains.color]])
            if target_obj is not None and v is target_obj:
                target = [x, y]
    if target_obj is not None:
        assert target is not None, (env_id, seed)
    line = {"env": env_id, "seed": seed}
    if continued:
        line["continued"] = continued
    return line | {
        "width": grid.width,
        "height": grid.height,
        "grid": "".join(cells),
        "contains": contains,
        "agent": [int(u.agent_pos[0]), int(u.agent_pos[1]), int(u.agent_dir)],
        "mission": u.mission,
        "target": target,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=1000)
    parser.add_argument("--continued", type=int, default=20)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    with open(args.out, "wb") as raw:
        with gzip.GzipFile(filename="", mode="wb", fileobj=raw, compresslevel=9, mtime=0) as out:
            def write(line):
                out.write(json.dumps(line, separators=(",", ":")).encode() + b"\n")

            for env_id in FAMILY + DOORKEY:
                env = gym.make(env_id)
                for seed in range(args.seeds):
                    write(record(env_id, seed, env))
                for seed in range(args.continued):
                    env.reset(seed=seed)
                    for k in (1, 2, 3):
                        write(record(env_id, seed, env, continued=k))
                env.close()
                print(env_id, file=sys.stderr)


if __name__ == "__main__":
    main()
