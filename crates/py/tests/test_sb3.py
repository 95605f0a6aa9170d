"""srdqn.sb3.SRDQN, the SB3 plug-in: its exploration draws and its exploitation choices are the
Rust advisor's (srdqn.Advisor) on fixed states; it learns, saves and loads as SB3's DQN does."""

import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402
from gymnasium import spaces  # noqa: E402

import srdqn  # noqa: E402
from srdqn.sb3 import SRDQN  # noqa: E402

RULES = """% Right while far from the end; left or stay never.
do(right) :- far(D), D > 1.
do(stay)  :- far(1).
"""


class Line(gym.Env):
    """Cells 0..9, start at 0, reward 1 at 9; actions left, right, stay."""

    observation_space = spaces.Box(0, 9, (1,), np.uint8)
    action_space = spaces.Discrete(3)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos, self.t = 0, 0
        return np.array([0], np.uint8), {}

    def step(self, action):
        self.pos = min(max(self.pos + (action == 1) - (action == 0), 0), 9)
        self.t += 1
        done = self.pos == 9
        return np.array([self.pos], np.uint8), float(done), done, self.t >= 40, {}


def facts(obs, info):
    return [("far", 9 - int(obs[0]))]


@pytest.fixture()
def model(tmp_path):
    path = tmp_path / "line.lp"
    path.write_text(RULES)
    return SRDQN("MlpPolicy", Line(), rules=path, feature_map=facts,
                 action_names=["left", "right", "stay"], learning_starts=100, seed=0), path


def chi_square(counts, expected):
    return float(((counts - expected) ** 2 / expected).sum())


def test_exploration_draws_follow_the_rust_advisors_weights(model):
    m, path = model
    native = srdqn.Advisor([(str(path), path.read_text())], ["left", "right", "stay"], 0.8, "both")
    m.exploration_rate = 1.0  # every draw explores
    for cell in (0, 8):
        obs = np.array([[cell]], np.uint8)
        weights = np.asarray(native.exploration_weights(facts(obs[0], {})))
        n = 20_000
        counts = np.bincount([int(m.predict(obs)[0][0]) for _ in range(n)], minlength=3)
        # χ² with 2 degrees of freedom: 13.8 is its 0.1% tail.
        assert chi_square(counts, n * weights / weights.sum()) < 13.8


def test_exploitation_is_the_argmax_of_the_rust_rescaled_q_values(model, monkeypatch):
    m, path = model
    native = srdqn.Advisor([(str(path), path.read_text())], ["left", "right", "stay"], 0.8, "both")
    m.exploration_rate = 0.3
    monkeypatch.setattr(np.random, "rand", lambda: 1.0)  # never explore
    import torch as th

    for cell in range(9):
        obs = np.array([[cell]], np.uint8)
        with th.no_grad():
            q = m.q_net(m.policy.obs_to_tensor(obs)[0]).numpy()[0].tolist()
        expected = int(np.argmax(native.rescaled_q(facts(obs[0], {}), q, 0.3)))
        assert int(m.predict(obs)[0][0]) == expected


def test_it_learns_saves_and_loads_as_sb3s_dqn(model, tmp_path):
    m, _ = model
    m.learn(total_timesteps=3000)
    assert m.advised_steps > 0
    # ε per episode: constant within an episode, SB3's schedule at episode ends.
    assert 0.3 <= m.exploration_rate < 1.0
    m.save(tmp_path / "model.zip")
    loaded = SRDQN.load(tmp_path / "model.zip", env=Line(), feature_map=facts)
    obs = np.array([[3]], np.uint8)
    assert loaded.predict(obs, deterministic=True)[0] == m.predict(obs, deterministic=True)[0]
    loaded.learn(total_timesteps=500, reset_num_timesteps=False)
