"""PyTorch parity fixtures for crates/nn (run through tools/nn_parity.sh).

For each case the script builds the network in PyTorch with weights drawn by numpy from a fixed
seed (in PyTorch's default-init ranges), a batch of u8 observations, actions, rewards, dones and
a separate target network, then performs SB3's DQN gradient step three times on that batch:

    with no_grad: target_q = r + (1 - done) * gamma * target_net(next_obs).max(1)
    loss = F.smooth_l1_loss(q_net(obs).gather(1, a), target_q)
    optimizer.zero_grad(); loss.backward()
    clip_grad_norm_(params, max_grad_norm); optimizer.step()     # torch.optim.Adam

and writes crates/nn/tests/data/<case>.json with the parameters (in srdqn-nn's layout, see
below), the batch, Q-values, targets, loss, gradients before clipping, gradient norm before
clipping, and the parameters after one and after three steps.

Parameter layout = srdqn-nn's `QNetwork::param_info` order: every layer's weight then bias,
PyTorch shapes. The dueling head is one srdqn "head" tensor of 1 + A rows whose row 0 is the
value stream: PyTorch's separate value/advantage Linear layers are concatenated.
Observations are MiniGrid's image[i][j][c] flat (i*7+j)*3+c; the CNN sees them as NHWC and
PyTorch gets obs.view(B, 7, 7, 3).permute(0, 3, 1, 2).
"""

import argparse
import json
import os

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

torch.set_num_threads(1)


class Mlp(nn.Module):
    def __init__(self, obs_len, hidden, n_actions, dueling, scale):
        super().__init__()
        self.scale = scale
        layers, w = [], obs_len
        for h in hidden:
            layers += [nn.Linear(w, h), nn.ReLU()]
            w = h
        self.body = nn.Sequential(*layers)
        self.dueling = dueling
        if dueling:
            self.v = nn.Linear(w, 1)
            self.a = nn.Linear(w, n_actions)
        else:
            self.head = nn.Linear(w, n_actions)

    def features(self, obs):
        return self.body(obs.float() * self.scale)

    def forward(self, obs):
        h = self.features(obs)
        if self.dueling:
            v, a = self.v(h), self.a(h)
            return v + a - a.mean(dim=1, keepdim=True)
        return self.head(h)

    def rust_params(self):
        """(name, tensor or list of tensors to concatenate) in srdqn-nn order."""
        out = []
        lin = [m for m in self.body if isinstance(m, nn.Linear)]
        for i, m in enumerate(lin):
            out += [(f"linear{i}.weight", [m.weight]), (f"linear{i}.bias", [m.bias])]
        if self.dueling:
            out += [("head.weight", [self.v.weight, self.a.weight]), ("head.bias", [self.v.bias, self.a.bias])]
        else:
            out += [("head.weight", [self.head.weight]), ("head.bias", [self.head.bias])]
        return out


class Cnn(Mlp):
    def __init__(self, hidden, n_actions, dueling, scale):
        super().__init__(64, hidden, n_actions, dueling, scale)
        self.convs = nn.Sequential(
            nn.Conv2d(3, 16, 2), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(16, 32, 2), nn.ReLU(),
            nn.Conv2d(32, 64, 2), nn.ReLU(),
            nn.Flatten(),
        )

    def features(self, obs):
        x = obs.float() * self.scale
        x = x.view(-1, 7, 7, 3).permute(0, 3, 1, 2)
        return self.body(self.convs(x))

    def rust_params(self):
        conv = [m for m in self.convs if isinstance(m, nn.Conv2d)]
        out = []
        for i, m in enumerate(conv):
            out += [(f"conv{i}.weight", [m.weight]), (f"conv{i}.bias", [m.bias])]
        return out + super().rust_params()


def fill(net, rng):
    """numpy weights in PyTorch's default-init ranges U(-1/sqrt(fan_in), 1/sqrt(fan_in))."""
    with torch.no_grad():
        for m in net.modules():
            if isinstance(m, (nn.Linear, nn.Conv2d)):
                fan_in = m.weight[0].numel()
                bound = 1.0 / np.sqrt(fan_in)
                for p in (m.weight, m.bias):
                    p.copy_(torch.from_numpy(rng.uniform(-bound, bound, size=tuple(p.shape)).astype(np.float32)))


def flat(tensors, grad=False):
    ts = [t.grad if grad else t for t in tensors]
    return torch.cat([t.detach().reshape(-1) for t in ts]).tolist()


def dump_params(net, grad=False):
    return [
        {"name": name, "shape": [sum(t.shape[0] for t in ts)] + list(ts[0].shape[1:]), "values": flat(ts, grad)}
        for name, ts in net.rust_params()
    ]


def make_obs(rng, kind, batch):
    if kind == "cnn":
        obj = rng.integers(0, 11, size=(batch, 49))
        col = rng.integers(0, 6, size=(batch, 49))
        st = rng.integers(0, 3, size=(batch, 49))
        return np.stack([obj, col, st], axis=2).reshape(batch, 147).astype(np.uint8)
    return rng.integers(0, 11, size=(batch, 147)).astype(np.uint8)


def run_case(name, kind, hidden, dueling, scale, max_grad_norm, lr, seed, batch=32, n_actions=7, gamma=0.99):
    rng = np.random.default_rng(seed)
    build = (lambda: Mlp(147, hidden, n_actions, dueling, scale)) if kind == "mlp" else (lambda: Cnn(hidden, n_actions, dueling, scale))
    net, target = build(), build()
    fill(net, rng)
    fill(target, rng)
    obs = make_obs(rng, kind, batch)
    next_obs = make_obs(rng, kind, batch)
    actions = rng.integers(0, n_actions, size=batch)
    rewards = rng.uniform(-1.0, 2.0, size=batch).astype(np.float32)
    dones = (rng.uniform(size=batch) < 0.25).astype(np.float32)

    case = {
        "name": name, "kind": kind, "hidden": hidden, "dueling": dueling, "scale": scale,
        "n_actions": n_actions, "batch": batch, "gamma": gamma, "lr": lr, "max_grad_norm": max_grad_norm,
        "torch_version": torch.__version__, "numpy_seed": seed,
        "params": dump_params(net), "target_params": dump_params(target),
        "obs": obs.reshape(-1).tolist(), "next_obs": next_obs.reshape(-1).tolist(),
        "actions": actions.tolist(), "rewards": rewards.tolist(), "dones": dones.tolist(),
    }
    obs_t, next_t = torch.from_numpy(obs), torch.from_numpy(next_obs)
    act_t = torch.from_numpy(actions).long().reshape(-1, 1)
    rew_t, done_t = torch.from_numpy(rewards), torch.from_numpy(dones)
    with torch.no_grad():
        case["q_values"] = net(obs_t).reshape(-1).tolist()
        next_q = target(next_t)
        case["target_next_q"] = next_q.reshape(-1).tolist()
        target_q = rew_t + (1 - done_t) * gamma * next_q.max(dim=1).values
    case["targets"] = target_q.tolist()

    opt = torch.optim.Adam(net.parameters(), lr=lr)  # betas (0.9, 0.999), eps 1e-8
    steps = []
    for step in range(3):
        q = net(obs_t).gather(1, act_t).squeeze(1)
        loss = F.smooth_l1_loss(q, target_q)
        opt.zero_grad()
        loss.backward()
        grads = dump_params(net, grad=True)
        norm = torch.nn.utils.clip_grad_norm_(net.parameters(), max_grad_norm)
        opt.step()
        steps.append({"loss": loss.item(), "grad_norm": norm.item(), "clipped": bool(norm.item() > max_grad_norm),
                      "grads": grads, "params_after": dump_params(net)})
    case["steps"] = steps
    return case


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    cases = [
        run_case("mlp", "mlp", [64, 64], False, 1.0, 10.0, 1e-3, 1),
        # max_grad_norm small enough that clipping is active in every step.
        run_case("mlp_dueling", "mlp", [64, 64], True, 1.0, 0.5, 1e-3, 2),
        run_case("cnn", "cnn", [], False, 0.1, 10.0, 1e-3, 3),
    ]
    for c in cases:
        path = os.path.join(args.out, c["name"] + ".json")
        with open(path, "w") as f:
            json.dump(c, f, separators=(",", ":"))
        print(f"{path}: loss {c['steps'][0]['loss']:.6f}, grad norm {c['steps'][0]['grad_norm']:.4f}, "
              f"clipped {[s['clipped'] for s in c['steps']]}")


if __name__ == "__main__":
    main()
