"""Stable-Baselines3's DQN on our DoorKey and on MiniGrid's, through the Gymnasium API.

The same agent (SB3's ``DQN``, ``MlpPolicy`` on the flattened 7x7x3 image, MiniGrid's seven
actions) trains for the same number of steps on ``srdqn/DoorKey-8x8-v0`` (stepped in Rust)
and on ``MiniGrid-DoorKey-8x8-v0`` (``ImgObsWrapper`` + ``FlattenObservation``, the same
observations). A wrapper times every ``reset`` and ``step``, so the script prints, for both,
the wall time of training, the part of it spent in the environment, and the speed-ups: the
environment's (the env-bound part) and the whole run's (SB3's network updates in PyTorch cost
the same on both, so the whole-run speed-up is bounded by them).

Not run by CI: SB3 pulls in PyTorch (about 5.5 GB with CUDA). To run it::

    tools/py_dev.sh                                   # build srdqn into crates/py/.venv
    crates/py/.venv/bin/pip install stable-baselines3 # (CPU-only torch first, if you like:
    #   pip install torch --index-url https://download.pytorch.org/whl/cpu)
    crates/py/.venv/bin/python crates/py/examples/sb3_doorkey.py --steps 50000

``--env-only`` skips SB3 and times random-action rollouts of both environments alone (no
PyTorch needed).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import srdqn  # noqa: F401  (registers srdqn/...)


class EnvTimer(gym.Wrapper):
    """Accumulates the wall time spent in the wrapped environment's ``reset`` and ``step``."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.seconds = 0.0
        self.steps = 0

    def reset(self, **kwargs):
        t = time.perf_counter()
        out = self.env.reset(**kwargs)
        self.seconds += time.perf_counter() - t
        return out

    def step(self, action):
        t = time.perf_counter()
        out = self.env.step(action)
        self.seconds += time.perf_counter() - t
        self.steps += 1
        return out


def make_ours(size: int) -> EnvTimer:
    return EnvTimer(gym.make(f"srdqn/DoorKey-{size}x{size}-v0", obs_mode="flat"))


def make_minigrid(size: int) -> EnvTimer:
    import minigrid  # noqa: F401  (registers MiniGrid-...)
    from minigrid.wrappers import ImgObsWrapper

    env = gym.make(f"MiniGrid-DoorKey-{size}x{size}-v0")
    return EnvTimer(gym.wrappers.FlattenObservation(ImgObsWrapper(env)))


def train_sb3(env: EnvTimer, steps: int, seed: int) -> float:
    from stable_baselines3 import DQN

    model = DQN(
        "MlpPolicy",
        env,
        learning_starts=1000,
        buffer_size=min(steps, 100_000),
        exploration_fraction=0.5,
        target_update_interval=1000,
        seed=seed,
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return time.perf_counter() - start


def random_rollouts(env: EnvTimer, steps: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    env.reset(seed=seed)
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(int(rng.integers(7)))
        if terminated or truncated:
            env.reset()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20_000, help="env steps for each")
    parser.add_argument("--size", type=int, default=8, choices=[5, 6, 8, 16])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--env-only", action="store_true", help="random actions, no SB3")
    args = parser.parse_args()

    run = random_rollouts if args.env_only else train_sb3
    what = "random-action rollouts" if args.env_only else "SB3 DQN training"
    results = {}
    for name, make in (("srdqn", make_ours), ("minigrid", make_minigrid)):
        env = make(args.size)
        total = run(env, args.steps, args.seed)
        results[name] = (total, env.seconds, env.steps)
        env.close()
        print(
            f"{name:9s} {what}, DoorKey-{args.size}x{args.size}, {env.steps} steps: "
            f"{total:8.2f} s total, {env.seconds:8.3f} s in the environment "
            f"({env.steps / max(env.seconds, 1e-12):,.0f} env steps/s)"
        )
    (ours_total, ours_env, _), (mg_total, mg_env, _) = results["srdqn"], results["minigrid"]
    print(f"environment speed-up (env-bound part): {mg_env / max(ours_env, 1e-12):,.1f}x")
    print(
        f"whole-run speed-up: {mg_total / max(ours_total, 1e-12):.2f}x "
        f"(time saved: {mg_total - ours_total:.2f} s of {mg_total:.2f} s)"
    )


if __name__ == "__main__":
    main()
