"""MiniGrid DoorKey throughput: random actions, auto-reset, image observation every step.
Prints `name steps_per_second ns_per_step` lines like crates/env/examples/throughput.rs."""
import sys
import time

import gymnasium as gym
import minigrid  # noqa: F401  (registers the environments)
from minigrid.wrappers import ImgObsWrapper

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 200_000
for size in (5, 8, 16):
    env = ImgObsWrapper(gym.make(f"MiniGrid-DoorKey-{size}x{size}-v0"))
    env.reset(seed=0)
    env.action_space.seed(1)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    seconds = time.perf_counter() - start
    print(f"DoorKey-{size}x{size} {steps / seconds:.0f} {seconds * 1e9 / steps:.1f}")
