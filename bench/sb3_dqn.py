"""Stable-Baselines3 DQN on MiniGrid DoorKey with the settings of srdqn's configs, one torch
thread. Used by bench/dqn_vs_sb3.sh (throughput) and bench/parity_sb3.sh (learning curves).

Usage: sb3_dqn.py --size 8 --steps 50000 --seed 0 [--eval-freq N --eval-episodes K --out CSV]
         [--gamma G --learning-starts N --buffer-size N --target-update N --actions minigrid|paper]
Prints `steps_per_second S` on the last line."""
import argparse
import time

import gymnasium as gym
import minigrid  # noqa: F401  (registers the environments)
import numpy as np
import torch
from gymnasium.wrappers import FlattenObservation
from minigrid.wrappers import ImgObsWrapper
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback

p = argparse.ArgumentParser()
p.add_argument("--size", type=int, default=8)
p.add_argument("--steps", type=int, default=50_000)
p.add_argument("--seed", type=int, default=0)
p.add_argument("--gamma", type=float, default=0.99)
p.add_argument("--learning-starts", type=int, default=1000)
p.add_argument("--buffer-size", type=int, default=100_000)
p.add_argument("--target-update", type=int, default=10_000)
p.add_argument("--actions", choices=["minigrid", "paper"], default="minigrid")
p.add_argument("--eval-freq", type=int, default=0)
p.add_argument("--eval-episodes", type=int, default=50)
p.add_argument("--out", default=None, help="CSV of greedy evaluations: step,mean_return,success_rate")
args = p.parse_args()
torch.set_num_threads(1)

PAPER = [0, 1, 2, 3, 5]  # left, right, forward, pickup, toggle


class PaperActions(gym.ActionWrapper):
    def __init__(self, env):
        super().__init__(env)
        self.action_space = gym.spaces.Discrete(len(PAPER))

    def action(self, a):
        return PAPER[int(a)]


def make():
    env = FlattenObservation(ImgObsWrapper(gym.make(f"MiniGrid-DoorKey-{args.size}x{args.size}-v0")))
    return PaperActions(env) if args.actions == "paper" else env


class Evaluate(BaseCallback):
    """Greedy evaluation on fixed seeds every eval_freq steps."""

    def __init__(self):
        super().__init__()
        self.env = make()
        self.rows = []

    def evaluate(self):
        returns = []
        for k in range(args.eval_episodes):
            obs, _ = self.env.reset(seed=10_000 + k)
            done, ret = False, 0.0
            while not done:
                action, _ = self.model.predict(obs, deterministic=True)
                obs, r, term, trunc, _ = self.env.step(action)
                ret += r
                done = term or trunc
            returns.append(ret)
        self.rows.append((self.num_timesteps, float(np.mean(returns)), float(np.mean(np.array(returns) > 0))))

    def _on_step(self):
        if args.eval_freq and self.num_timesteps % args.eval_freq == 0:
            self.evaluate()
        return True


env = make()
model = DQN(
    "MlpPolicy",
    env,
    gamma=args.gamma,
    learning_starts=args.learning_starts,
    buffer_size=args.buffer_size,
    target_update_interval=args.target_update,
    train_freq=4,
    batch_size=32,
    seed=args.seed,
    device="cpu",
)
callback = Evaluate() if args.eval_freq else None
start = time.perf_counter()
model.learn(total_timesteps=args.steps, callback=callback)
seconds = time.perf_counter() - start
if callback is not None and args.out:
    with open(args.out, "w") as f:
        f.write("step,mean_return,success_rate\n")
        for step, mean, success in callback.rows:
            f.write(f"{step},{mean},{success}\n")
# Evaluation time is inside `seconds` only when evaluating; the throughput bench does not.
print(f"steps_per_second {args.steps / seconds:.1f}")
