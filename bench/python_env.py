"""The Rust learner driving a Python environment, against that environment alone.

MiniGrid's own DoorKey-8x8 (``gym.make``, the ``minigrid`` package), side by side, alternating
the cases ``--repeats`` times, one core:

- ``loop``: the environment stepped in a Python loop with random actions (``action_space
  .sample()``), reset when an episode ends;
- ``srdqn``: ``srdqn.train(env=...)``, SR-DQN with the paper's DoorKey rules and
  ``srdqn.minigrid.facts`` (the feature map and the reasoning included), the same number of
  env steps, no evaluations;
- ``srdqn_dqn``: the same without rules (DQN);
- ``sb3`` (with ``--sb3``, needs stable-baselines3): SB3's DQN on the same environment
  (``ImgObsWrapper`` + ``FlattenObservation``), the same steps and settings.

Prints seconds per case and the ratios: srdqn/loop − 1 is the learner's overhead over the
environment alone; sb3/srdqn the speed-up over SB3.

Usage: python_env.py [--steps N] [--repeats R] [--sb3]
"""

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import minigrid  # noqa: F401  (registers MiniGrid's ids)

import srdqn

ROOT = Path(__file__).resolve().parents[1]
RULES = [ROOT / "rules/doorkey/policy.lp", ROOT / "rules/doorkey/action_map.lp"]
ENV_ID = "MiniGrid-DoorKey-8x8-v0"

p = argparse.ArgumentParser()
p.add_argument("--steps", type=int, default=50_000)
p.add_argument("--repeats", type=int, default=3)
p.add_argument("--sb3", action="store_true")
args = p.parse_args()

CONFIG = {
    "seed": 0,
    "budget": {"total_timesteps": args.steps},
    "eval": {"eval_freq": 0, "n_eval_episodes": 0},
    "agent": {"learning_starts": 1000, "buffer_size": 100_000, "gamma": 0.95},
}


def loop() -> float:
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(args.steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return time.perf_counter() - start


def run(guided: bool) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        kwargs = dict(rules=[str(r) for r in RULES], feature_map=srdqn.minigrid.facts) if guided else {}
        start = time.perf_counter()
        srdqn.train(CONFIG, Path(tmp) / "run", env=gym.make(ENV_ID), **kwargs)
        return time.perf_counter() - start


def sb3() -> float:
    import torch
    from gymnasium.wrappers import FlattenObservation
    from minigrid.wrappers import ImgObsWrapper
    from stable_baselines3 import DQN

    torch.set_num_threads(1)
    env = FlattenObservation(ImgObsWrapper(gym.make(ENV_ID)))
    model = DQN("MlpPolicy", env, learning_starts=1000, buffer_size=100_000, gamma=0.95, seed=0)
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    return time.perf_counter() - start


cases = {"loop": loop, "srdqn": lambda: run(True), "srdqn_dqn": lambda: run(False)}
if args.sb3:
    cases["sb3"] = sb3
times = {name: [] for name in cases}
for _ in range(args.repeats):
    for name, case in cases.items():
        times[name].append(case())
print(f"{ENV_ID}, {args.steps} env steps, {args.repeats} repeats (median seconds); "
      f"CPU {os.uname().machine}")
med = {name: statistics.median(t) for name, t in times.items()}
for name, t in med.items():
    print(f"{name:10s} {t:8.2f} s  {args.steps / t:10.0f} steps/s  runs {', '.join(f'{x:.2f}' for x in times[name])}")
print(f"SR-DQN's learner over the environment alone: {100 * (med['srdqn'] / med['loop'] - 1):+.1f}%")
print(f"DQN's learner over the environment alone:    {100 * (med['srdqn_dqn'] / med['loop'] - 1):+.1f}%")
if "sb3" in med:
    print(f"SB3's DQN / SR-DQN per env step: {med['sb3'] / med['srdqn']:.1f}x")
