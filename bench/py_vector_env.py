"""Steps per second from Python: srdqn's DoorKeyVectorEnv against MiniGrid 3.2.0's DoorKey in
gymnasium.vector.SyncVectorEnv, N = 1, 16, 64, random actions, the 7x7x3 image observation
(ImgObsWrapper on MiniGrid's side, obs_mode="image" on ours), one core, next-step autoreset
on both sides.

Run through bench/py_vector_env.sh (it builds the package into crates/py/.venv).
Usage: py_vector_env.py [SECONDS_PER_CASE]
"""

import sys
import time

import gymnasium as gym
import numpy as np
from minigrid.envs import DoorKeyEnv
from minigrid.wrappers import ImgObsWrapper

import srdqn


def rate(envs, seconds):
    n = envs.num_envs
    rng = np.random.default_rng(0)
    actions = rng.integers(0, envs.single_action_space.n, size=(4096, n))
    envs.reset(seed=0)
    steps, i, start = 0, 0, time.perf_counter()
    while True:
        for _ in range(64):
            envs.step(actions[i % 4096])
            i += 1
        steps += 64 * n
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    print(f"DoorKey-8x8, random actions, image observations, {seconds:g} s per case")
    print(f"{'N':>4} {'srdqn steps/s':>15} {'srdqn copy=False':>17} {'MiniGrid Sync':>14} {'ratio':>7}")
    for n in (1, 16, 64):
        ours = rate(srdqn.DoorKeyVectorEnv(num_envs=n, size=8, obs_mode="image"), seconds)
        ours_nocopy = rate(
            srdqn.DoorKeyVectorEnv(num_envs=n, size=8, obs_mode="image", copy=False), seconds
        )
        sync = gym.vector.SyncVectorEnv(
            [lambda: ImgObsWrapper(DoorKeyEnv(size=8)) for _ in range(n)]
        )
        theirs = rate(sync, seconds)
        print(f"{n:>4} {ours:>15,.0f} {ours_nocopy:>17,.0f} {theirs:>14,.0f} {ours / theirs:>6.0f}x")


if __name__ == "__main__":
    main()
