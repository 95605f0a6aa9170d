"""SR-DQN on a MiniGrid environment of the ``minigrid`` package itself: the Rust learner steps
``gym.make("MiniGrid-Unlock-v0")``, the shipped partial policy (``rules/minigrid/unlock.lp``
with DoorKey's action map) advises it through ``srdqn.minigrid.facts``.

Usage: python minigrid_srdqn.py [--steps N] [--out DIR] [--env ID]
"""

import argparse
import csv
from pathlib import Path

import gymnasium as gym
import minigrid  # noqa: F401  (registers MiniGrid's ids)

import srdqn

ROOT = Path(__file__).resolve().parents[3]
POLICIES = {
    "MiniGrid-Unlock-v0": "rules/minigrid/unlock.lp",
    "MiniGrid-KeyCorridorS3R1-v0": "rules/minigrid/keycorridor.lp",
    "MiniGrid-UnlockPickup-v0": "rules/minigrid/pickup.lp",
}

p = argparse.ArgumentParser()
p.add_argument("--env", default="MiniGrid-Unlock-v0", choices=sorted(POLICIES))
p.add_argument("--steps", type=int, default=50_000)
p.add_argument("--out", default="/tmp/minigrid_srdqn")
args = p.parse_args()

run = srdqn.train(
    {
        "seed": 0,
        "budget": {"total_timesteps": args.steps},
        "eval": {"eval_freq": args.steps // 5, "n_eval_episodes": 20},
        # The paper's DoorKey agent (configs/paper/doorkey.toml).
        "agent": {"gamma": 0.95, "learning_starts": 1000, "exploration_schedule": "paper",
                  "exploration_final_eps": 0.3, "exploration_fraction": 0.3,
                  "target_update_interval": 1000},
    },
    args.out,
    env=gym.make(args.env),
    rules=[ROOT / POLICIES[args.env], ROOT / "rules/doorkey/action_map.lp"],
    feature_map=srdqn.minigrid.facts,
    force=True,
)
rows = list(csv.DictReader(open(run / "episodes.csv")))
wins = [float(r["return"]) > 0 for r in rows]
tenth = max(1, len(wins) // 10)
print(f"{args.env}: {len(rows)} training episodes; solved {sum(wins[:tenth])}/{tenth} in the "
      f"first tenth, {sum(wins[-tenth:])}/{tenth} in the last")
for r in csv.DictReader(open(run / "evals.csv")):
    print(f"  greedy at step {r['step']}: success {float(r['success_rate']):.2f}")
