"""SR-DQN as a Stable-Baselines3 algorithm (``srdqn.sb3.SRDQN``) on MiniGrid's DoorKey-5x5,
with the paper's DoorKey rules and ``srdqn.minigrid.facts``, beside SB3's plain DQN with the
same settings. Needs stable-baselines3 (PyTorch).

Usage: python sb3_srdqn.py [--steps N]
"""

import argparse
from pathlib import Path

import gymnasium as gym
import minigrid  # noqa: F401
import numpy as np
from minigrid.wrappers import ImgObsWrapper
from stable_baselines3 import DQN
from stable_baselines3.common.evaluation import evaluate_policy

import srdqn
from srdqn.sb3 import SRDQN

ROOT = Path(__file__).resolve().parents[3]
p = argparse.ArgumentParser()
p.add_argument("--steps", type=int, default=30_000)
args = p.parse_args()


class ImageOnly(gym.ObservationWrapper):
    """MiniGrid's image alone, for the network and the feature map (DoorKey's rules read the
    view only)."""

    def __init__(self, env):
        super().__init__(env)
        self.observation_space = env.observation_space["image"]

    def observation(self, obs):
        return obs["image"]


def facts(image, info):
    # SB3 hands the feature map the network's observation (the image); DoorKey's rules need
    # no mission.
    return srdqn.minigrid.facts({"image": image, "mission": ""}, info)


settings = dict(learning_starts=1000, gamma=0.95, target_update_interval=1000, seed=0, verbose=0)
env = ImageOnly(gym.make("MiniGrid-DoorKey-5x5-v0"))
sr = SRDQN("MlpPolicy", env, rules=[ROOT / "rules/doorkey/policy.lp"],
           action_map=ROOT / "rules/doorkey/action_map.lp", feature_map=facts, **settings)
sr.learn(total_timesteps=args.steps)
plain = DQN("MlpPolicy", ImageOnly(gym.make("MiniGrid-DoorKey-5x5-v0")),
            exploration_fraction=0.3, exploration_final_eps=0.3, **settings)
plain.learn(total_timesteps=args.steps)
for name, model in (("SR-DQN (SB3)", sr), ("DQN (SB3)", plain)):
    mean, std = evaluate_policy(model, model.get_env(), n_eval_episodes=20)
    print(f"{name}: greedy return {mean:.3f} ± {std:.3f} after {args.steps} steps")
print(f"SR-DQN's advised steps: {sr.advised_steps}")
