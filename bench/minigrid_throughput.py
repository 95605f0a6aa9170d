"""MiniGrid throughput (DoorKey and the key/door/box/ball family): random actions, auto-reset,
image observation every step.
Prints `name steps_per_second ns_per_step` lines like crates/env/examples/throughput.rs."""
import sys
import time

import gymnasium as gym
import minigrid  # noqa: F401  (registers the environments)
from minigrid.wrappers import ImgObsWrapper

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 200_000
FAMILY = [
    "Unlock-v0",
    "UnlockPickup-v0",
    "BlockedUnlockPickup-v0",
    "KeyCorridorS3R1-v0",
    "KeyCorridorS3R2-v0",
    "KeyCorridorS3R3-v0",
    "KeyCorridorS4R3-v0",
    "KeyCorridorS5R3-v0",
    "KeyCorridorS6R3-v0",
    "ObstructedMaze-1Dl-v0",
    "ObstructedMaze-1Dlh-v0",
    "ObstructedMaze-1Dlhb-v0",
]
ids = [(f"DoorKey-{s}x{s}", f"MiniGrid-DoorKey-{s}x{s}-v0") for s in (5, 8, 16)]
ids += [(f"MiniGrid-{i}", f"MiniGrid-{i}") for i in FAMILY]
for name, env_id in ids:
    env = ImgObsWrapper(gym.make(env_id))
    env.reset(seed=0)
    env.action_space.seed(1)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    seconds = time.perf_counter() - start
    print(f"{name} {steps / seconds:.0f} {seconds * 1e9 / steps:.1f}")
