"""Policy.weights and Policy.export: the safetensors file read by the ``safetensors`` package,
a NumPy forward pass from its tensors and metadata alone equal to ``Policy.q_values``; errors."""

import json

import numpy as np
import pytest
from safetensors import safe_open
from safetensors.numpy import load_file

import srdqn

OFFICE = """seed = 3
[env]
name = "officeworld"
[budget]
total_timesteps = 2000
[eval]
eval_freq = 1000
n_eval_episodes = 2
[agent]
learning_starts = 500
buffer_size = 5000
"""


def doorkey(**agent):
    return {
        "seed": 4,
        "env": {"name": "doorkey", "size": 5, "actions": "paper", "max_steps": 8},
        "budget": {"total_timesteps": 800},
        "eval": {"eval_freq": 800, "n_eval_episodes": 1},
        "agent": {"learning_starts": 300, "buffer_size": 2000, **agent},
    }


@pytest.fixture(scope="module")
def office(tmp_path_factory):
    return srdqn.load(srdqn.train(OFFICE, tmp_path_factory.mktemp("office") / "run"))


@pytest.fixture(scope="module")
def one_hot_dueling(tmp_path_factory):
    config = doorkey(extensions={"obs_encoding": "one_hot", "dueling": True})
    return srdqn.load(srdqn.train(config, tmp_path_factory.mktemp("onehot") / "run"))


def observations(policy, n, seed=0):
    """Observations of the run's environment: resets and random steps."""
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


def first_input(arch, obs):
    """The first module's input for a batch of flat observations, from the metadata alone."""
    inp = arch["input"]
    if inp["encoding"] == "raw":
        return obs.astype(np.float32) * np.float32(inp["obs_scale"])
    assert inp["encoding"] == "one_hot" and inp["group"] == 1
    # Entry e of value v is input sum_{d < e}(highs_d + 1) + v.
    sizes = np.asarray(inp["highs"]) + 1
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    x = np.zeros((len(obs), inp["length"]), dtype=np.float32)
    x[np.arange(len(obs))[:, None], offsets[None, :] + obs] = 1.0
    return x


def forward(tensors, arch, obs, prefix=""):
    """The nn.Sequential the metadata lists, in NumPy float32."""
    x = first_input(arch, obs)
    for i, module in enumerate(arch["modules"]):
        if module["class"] == "Linear":
            w, b = tensors[f"{prefix}{i}.weight"], tensors[f"{prefix}{i}.bias"]
            assert w.shape == (module["out_features"], module["in_features"])
            x = x @ w.T + b
        else:
            assert module["class"] == "ReLU", module
            x = np.maximum(x, 0)
    return x


def test_the_exported_file_computes_the_policys_q_values(office, tmp_path):
    path = office.export(tmp_path / "model.safetensors")
    tensors = load_file(str(path))
    assert set(tensors) == {"0.weight", "0.bias", "2.weight", "2.bias", "4.weight", "4.bias"}
    assert all(t.dtype == np.float32 for t in tensors.values())
    assert tensors["0.weight"].shape == (64, 114)
    # weights() holds the same arrays, in module order.
    weights = office.weights()
    assert list(weights) == ["0.weight", "0.bias", "2.weight", "2.bias", "4.weight", "4.bias"]
    for name, value in weights.items():
        assert value.dtype == np.float32
        np.testing.assert_array_equal(value, tensors[name])
    with safe_open(str(path), framework="np") as f:
        metadata = f.metadata()
    assert metadata["format"] == "pt"
    arch = json.loads(metadata["srdqn"])
    assert arch == office.architecture()
    assert arch["action_names"] == office.action_names
    assert [m["class"] for m in arch["modules"]] == ["Linear", "ReLU", "Linear", "ReLU", "Linear"]
    assert metadata["config_toml"] == office.config_toml
    obs = observations(office, 50)
    np.testing.assert_allclose(forward(tensors, arch, obs), office.q_values(obs), rtol=0, atol=1e-5)


def test_sb3_names_hold_the_online_and_the_target_network(office, tmp_path):
    weights = office.weights("sb3")
    assert len(weights) == 12
    obs = observations(office, 10, seed=1)
    arch = office.architecture("sb3")
    assert arch["prefix"] == "q_net.q_net."
    for prefix in ["q_net.q_net.", "q_net_target.q_net."]:
        q = forward(weights, arch, obs, prefix)
        np.testing.assert_allclose(q, office.q_values(obs), rtol=0, atol=1e-5)
    path = office.export(tmp_path / "sb3.safetensors", layout="sb3")
    assert set(load_file(str(path))) == set(weights)


def test_a_one_hot_dueling_network_exports_as_a_linear_on_the_documented_encoding(
    one_hot_dueling, tmp_path
):
    arch = one_hot_dueling.architecture()
    assert arch["input"]["encoding"] == "one_hot"
    assert arch["dueling"] and arch["dueling_folded"]
    tensors = load_file(str(one_hot_dueling.export(tmp_path / "m.safetensors")))
    assert tensors["0.weight"].shape == (64, arch["input"]["length"])
    assert tensors["4.weight"].shape == (one_hot_dueling.n_actions, 64)
    obs = observations(one_hot_dueling, 50)
    q = one_hot_dueling.q_values(obs)
    np.testing.assert_allclose(forward(tensors, arch, obs), q, rtol=0, atol=1e-5)


def test_export_errors_raise_and_write_nothing(office, tmp_path):
    with pytest.raises(ValueError, match="'torch', 'sb3'|\"torch\", \"sb3\""):
        office.weights("keras")
    with pytest.raises(ValueError, match="is a folder"):
        office.export(tmp_path)
    with pytest.raises(OSError, match="cannot write"):
        office.export(tmp_path / "no-such-folder" / "m.safetensors")
    assert list(tmp_path.iterdir()) == []


def test_sb3_refuses_the_cnn_by_name(tmp_path):
    policy = srdqn.load(srdqn.train(doorkey(policy="CnnPolicy"), tmp_path / "run"))
    with pytest.raises(ValueError, match="NatureCNN"):
        policy.export(tmp_path / "m.safetensors", layout="sb3")
    assert not (tmp_path / "m.safetensors").exists()
    arch = policy.architecture()
    assert [m["class"] for m in arch["modules"]][:8] == [
        "Conv2d", "ReLU", "MaxPool2d", "Conv2d", "ReLU", "Conv2d", "ReLU", "Flatten"]
    assert arch["input"]["shape"] == [3, 7, 7]
