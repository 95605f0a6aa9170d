"""srdqn.train(env=...): the Rust learner on a Gymnasium environment written in Python, with a
feature map in Python and rules in a file."""

import csv

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import srdqn
from srdqn.external import FactError, World


class Corridor(gym.Env):
    """A corridor of ``length`` cells: start at 0, reward 1 at the end, 3 actions (left,
    right, stay). The observation is the agent's cell (Box of one uint8) and a Discrete(2)
    flag "at the end"; ``fail_at`` makes step number N raise (an environment's own bug)."""

    metadata = {"render_modes": ["ansi"]}

    def __init__(self, length=8, max_steps=40, fail_at=None, render_mode="ansi"):
        self.length, self.max_steps, self.fail_at = length, max_steps, fail_at
        self.render_mode = render_mode
        self.observation_space = spaces.Dict(
            {
                "cell": spaces.Box(0, length - 1, (1,), np.uint8),
                "end": spaces.Discrete(2),
                "note": spaces.Text(8),
            }
        )
        self.action_space = spaces.Discrete(3)
        self.pos, self.t, self.total_steps = 0, 0, 0

    def _obs(self):
        end = int(self.pos == self.length - 1)
        return {"cell": np.array([self.pos], np.uint8), "end": end, "note": "hi"}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = int(self.np_random.integers(0, 2))
        self.t = 0
        return self._obs(), {"distance": self.length - 1 - self.pos}

    def step(self, action):
        self.total_steps += 1
        if self.fail_at is not None and self.total_steps == self.fail_at:
            raise RuntimeError("the corridor broke")
        self.pos = min(max(self.pos + (1 if action == 1 else -1 if action == 0 else 0), 0), self.length - 1)
        self.t += 1
        terminated = self.pos == self.length - 1
        reward = 1.0 - 0.9 * self.t / self.max_steps if terminated else 0.0
        return self._obs(), reward, terminated, self.t >= self.max_steps, {"distance": self.length - 1 - self.pos}

    def render(self):
        return "".join("A" if i == self.pos else "." for i in range(self.length))


RULES = """% Go right while the end is not reached (the feature map says how far it is).
do(right) :- far(D), D > 0.
"""


def corridor_facts(obs, info):
    return [("far", int(info["distance"]))]


def string_facts(obs, info):
    return [f"far({int(info['distance'])})"]


CONFIG = {
    "seed": 1,
    "budget": {"total_timesteps": 4000},
    "eval": {"eval_freq": 2000, "n_eval_episodes": 5},
    "agent": {"learning_starts": 200, "buffer_size": 5000},
}


@pytest.fixture()
def rules(tmp_path):
    path = tmp_path / "corridor.lp"
    path.write_text(RULES)
    return path


def episodes(path):
    with open(path / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return [(r["step"], r["return"]) for r in rows]


def test_observations_become_bytes_by_the_documented_rule():
    world = World(Corridor(), corridor_facts, action_names=["left", "right", "stay"])
    # The Dict in its order (sorted keys): cell (a Box of 1), end (Discrete 2); the Text left out.
    assert world.obs_len == 2
    assert world.obs_highs == bytes([7, 1])
    obs, facts = world.reset(3)
    assert len(obs) == 2 and obs[1] == 0
    assert facts == []  # no inputs set: the rules read nothing
    world.set_inputs([("far", 1, "corridor.lp", 2, 17)])
    _, facts = world.reset(3)
    assert facts == [(0, (7 - obs[0],))]


def test_a_float_box_is_refused_naming_the_subspace():
    class Floats(Corridor):
        def __init__(self):
            super().__init__()
            self.observation_space = spaces.Dict({"x": spaces.Box(0.0, 1.0, (2,), np.float32)})

    with pytest.raises(ValueError, match=r"observation_space\['x'\]"):
        World(Floats())


def test_facts_the_rules_cannot_read_name_the_fact_the_step_and_the_rule():
    world = World(Corridor(), lambda o, i: ["far(1,2)"])
    world.set_inputs([("far", 1, "corridor.lp", 2, 17)])
    with pytest.raises(FactError, match=r"episode 0, step 0.*far/1, not far/2 \(corridor.lp:2:17\)"):
        world.reset(0)
    world = World(Corridor(), lambda o, i: ["near(1)"])
    world.set_inputs([("far", 1, "corridor.lp", 2, 17)])
    with pytest.raises(FactError, match="no rule reads near/1; the rules read far/1"):
        world.reset(0)
    world = World(Corridor(), lambda o, i: ["far(Key)"])
    world.set_inputs([("far", 1, "corridor.lp", 2, 17)])
    with pytest.raises(FactError, match="neither a plain constant"):
        world.reset(0)


def test_read_predicates_of_rule_files():
    got = srdqn.native.read_predicates([("a.lp", "do(right) :- far(D), D > 0, not wall.\n")])
    assert got == [("far", 1, "a.lp", 1, 14), ("wall", 0, "a.lp", 1, 33)]


def test_sr_dqn_on_a_python_environment_trains_and_is_reproducible(tmp_path, rules):
    a = srdqn.train(CONFIG, tmp_path / "a", env=Corridor(), rules=rules,
                    feature_map=corridor_facts, action_names=["left", "right", "stay"])
    b = srdqn.train(CONFIG, tmp_path / "b", env=Corridor(), rules=rules,
                    feature_map=string_facts, action_names=["left", "right", "stay"])
    # Same seed, same environment, the same facts given as tuples or as text: the same run.
    assert episodes(a) == episodes(b)
    config = (a / "config.toml").read_text()
    assert 'name = "external"' in config and "corridor.lp" in config
    # The rules steer exploration right: most episodes reach the end.
    rows = episodes(a)
    assert sum(float(r) > 0 for _, r in rows) > 0.5 * len(rows)


def test_an_exception_in_the_environment_stops_the_run_with_a_checkpoint(tmp_path, rules):
    out = tmp_path / "broken"
    with pytest.raises(RuntimeError, match="the corridor broke") as caught:
        srdqn.train(CONFIG, out, env=Corridor(fail_at=1500), rules=rules,
                    feature_map=corridor_facts, action_names=["left", "right", "stay"])
    assert "resume=True" in "".join(getattr(caught.value, "__notes__", []))
    assert (out / "checkpoint" / "state.json").is_file()
    assert not (out / "summary.json").exists()
    # Fixed, the run continues from its checkpoint to the end.
    srdqn.train(out=out, resume=True, env=Corridor(), feature_map=corridor_facts,
                action_names=["left", "right", "stay"])
    assert (out / "summary.json").is_file()


def test_without_env_an_external_run_says_where_its_environment_comes_from(tmp_path):
    with pytest.raises(srdqn.ConfigError, match="srdqn.train\\(env=") as caught:
        srdqn.train({"env": {"name": "external"}, **CONFIG}, tmp_path / "x")
    assert caught.value.key == "env.name"
