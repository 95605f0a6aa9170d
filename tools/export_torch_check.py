"""Exported weights in PyTorch and Stable-Baselines3: each gives the Rust network's Q-values.

Trains tiny runs with the ``srdqn`` package (an MLP, a one-hot dueling MLP, the MiniGrid CNN on
the 7x7 view and on a 9x9 full view), writes each with ``Policy.export``, then:

- builds the ``nn.Sequential`` that the file's ``srdqn`` metadata lists, loads the file with
  ``safetensors.torch.load_file`` and ``load_state_dict(strict=True)``, feeds it observations
  of the run's environment encoded as the metadata's ``input`` says, and compares with
  ``Policy.q_values``;
- for the MLPs, ``--layout sb3``: an SB3 ``DQN("MlpPolicy")`` on a space of the observation's
  kind (a ``Box`` for raw inputs, ``MultiDiscrete(highs + 1)`` for one-hot ones, which SB3
  one-hot encodes itself) takes the file with ``model.policy.load_state_dict(strict=True)``,
  and its ``q_net`` and ``q_net_target`` give the same Q-values.

Run by tools/export_torch_check.sh (it makes the virtual environment). Exit 1 on a mismatch.
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import torch
from safetensors import safe_open
from safetensors.torch import load_file
from torch import nn

import srdqn

TOL = 1e-5


def doorkey(**over):
    env = {"name": "doorkey", "size": 5, "actions": "paper", "max_steps": 8}
    env.update(over.pop("env", {}))
    return {
        "seed": 2,
        "env": env,
        "budget": {"total_timesteps": 800},
        "eval": {"eval_freq": 800, "n_eval_episodes": 1},
        "agent": {"learning_starts": 300, "buffer_size": 2000, **over},
    }


RUNS = {
    "mlp": doorkey(),
    "one-hot dueling mlp": doorkey(extensions={"obs_encoding": "one_hot", "dueling": True}),
    "cnn 7x7": doorkey(policy="CnnPolicy", extensions={"obs_scale": 0.1}),
    "cnn 9x9 full view, dueling": doorkey(
        policy="CnnPolicy", env={"size": 9, "observation": "full"}, extensions={"dueling": True}
    ),
}


def module(m):
    cls = m["class"]
    if cls == "Linear":
        return nn.Linear(m["in_features"], m["out_features"])
    if cls == "Conv2d":
        return nn.Conv2d(m["in_channels"], m["out_channels"], m["kernel_size"])
    if cls == "MaxPool2d":
        return nn.MaxPool2d(m["kernel_size"])
    return {"ReLU": nn.ReLU, "Flatten": nn.Flatten}[cls]()


def encode(arch, obs):
    """A batch of flat uint8 observations as the first module's input."""
    inp = arch["input"]
    if inp["encoding"] == "one_hot":
        assert inp["group"] == 1
        sizes = np.asarray(inp["highs"]) + 1
        offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        x = np.zeros((len(obs), inp["length"]), dtype=np.float32)
        x[np.arange(len(obs))[:, None], offsets[None, :] + obs] = 1.0
        return torch.from_numpy(x)
    x = torch.from_numpy(obs.astype(np.float32)) * inp["obs_scale"]
    if inp["encoding"] == "image":
        c, h, w = inp["shape"]
        x = x.view(len(obs), h, w, c).permute(0, 3, 1, 2)
    return x


def observations(policy, n=64, seed=0):
    env = policy.make_env()
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = []
    while len(out) < n:
        out.append(np.asarray(obs, dtype=np.uint8).reshape(-1))
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(policy.n_actions)))
        if terminated or truncated:
            obs, _ = env.reset(seed=int(rng.integers(1 << 31)))
    return np.stack(out)


def worst(a, b):
    return float(np.max(np.abs(np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64))))


def check_sb3(policy, arch, path, obs, expected):
    import gymnasium as gym
    from stable_baselines3 import DQN

    class Space(gym.Env):
        def __init__(self, space, n):
            self.observation_space, self.action_space = space, gym.spaces.Discrete(n)

    inp = arch["input"]
    if inp["encoding"] == "one_hot":
        space = gym.spaces.MultiDiscrete(np.asarray(inp["highs"]) + 1)
    else:
        space = gym.spaces.Box(0, 255, (inp["length"],), np.uint8)
    hidden = [m["out_features"] for m in arch["modules"] if m["class"] == "Linear"][:-1]
    model = DQN(
        "MlpPolicy",
        Space(space, policy.n_actions),
        policy_kwargs={"net_arch": hidden},
        learning_starts=0,
        buffer_size=10,
        device="cpu",
    )
    model.policy.load_state_dict(load_file(str(path)), strict=True)
    results = []
    with torch.no_grad():
        for net in [model.policy.q_net, model.policy.q_net_target]:
            results.append(worst(net(torch.from_numpy(obs)).numpy(), expected))
    return max(results)


def main() -> int:
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, config in RUNS.items():
            policy = srdqn.load(srdqn.train(config, Path(tmp) / name.replace(" ", "_")))
            path = policy.export(Path(tmp) / "model.safetensors")
            with safe_open(str(path), framework="pt") as f:
                arch = json.loads(f.metadata()["srdqn"])
            net = nn.Sequential(*[module(m) for m in arch["modules"]])
            net.load_state_dict(load_file(str(path)), strict=True)
            obs = observations(policy)
            expected = policy.q_values(obs)
            with torch.no_grad():
                err = worst(net(encode(arch, obs)).numpy(), expected)
            line = f"{name}: nn.Sequential of {len(arch['modules'])} modules, max |dQ| {err:.2e}"
            failures += err > TOL
            if arch["policy"] == "MlpPolicy":
                path = policy.export(Path(tmp) / "sb3.safetensors", layout="sb3")
                err = check_sb3(policy, policy.architecture("sb3"), path, obs, expected)
                line += f"; SB3 DQNPolicy (q_net, q_net_target) max |dQ| {err:.2e}"
                failures += err > TOL
            print(line)
    print("torch", torch.__version__, "OK" if not failures else f"{failures} MISMATCHES")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
