"""srdqn.train and srdqn.load: run folders, determinism, policies, errors, Ctrl-C and resume."""

import csv
import json
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import srdqn

TINY = """seed = 3
[env]
name = "officeworld"
[budget]
total_timesteps = 2000
[eval]
eval_freq = 1000
n_eval_episodes = 3
[agent]
learning_starts = 500
buffer_size = 5000
"""

DOORKEY = {
    "seed": 5,
    "env": {"name": "doorkey", "size": 5, "actions": "paper"},
    "budget": {"total_timesteps": 3000},
    "eval": {"eval_freq": 1500, "n_eval_episodes": 4},
    "agent": {"learning_starts": 500, "buffer_size": 5000, "policy": "CnnPolicy"},
}

RUN_FILES = ["config.toml", "episodes.csv", "evals.csv", "summary.json", "model.bin"]


def learning_columns(path):
    """episodes.csv without its timing columns (advisor_ms, wall_time)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if name not in ("advisor_ms", "wall_time")]
    assert len(keep) == len(rows[0]) - 2
    return [[row[i] for i in keep] for row in rows]


def last_eval(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))[-1]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    return srdqn.train(TINY, tmp_path_factory.mktemp("tiny") / "run")


def test_run_folder_files(tiny_run):
    for name in RUN_FILES:
        assert (tiny_run / name).is_file(), name
    assert not (tiny_run / "checkpoint").exists()
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert summary["steps"] == 2000
    assert summary["method"] == "DQN"
    rows = learning_columns(tiny_run / "episodes.csv")
    assert rows[0][:3] == ["step", "episode", "return"]
    assert len(rows) > 1


def test_same_config_and_seed_same_run(tiny_run, tmp_path):
    again = srdqn.train(TINY, tmp_path / "again")
    assert learning_columns(again / "episodes.csv") == learning_columns(tiny_run / "episodes.csv")
    assert (again / "evals.csv").read_bytes() == (tiny_run / "evals.csv").read_bytes()
    assert (again / "model.bin").read_bytes() == (tiny_run / "model.bin").read_bytes()
    other = srdqn.train(TINY, tmp_path / "other", seed=4)
    assert learning_columns(other / "episodes.csv") != learning_columns(tiny_run / "episodes.csv")
    assert srdqn.load(other).seed == 4


def test_config_as_file_dict_and_sets(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    a = srdqn.train(path, tmp_path / "from_path")
    b = srdqn.train(str(path), tmp_path / "from_str_path")
    c = srdqn.train(
        {"seed": 3, "env": {"name": "officeworld"}, "budget": {"total_timesteps": 2000},
         "eval": {"eval_freq": 1000, "n_eval_episodes": 3},
         "agent": {"learning_starts": 500, "buffer_size": 5000}},
        tmp_path / "from_dict",
    )
    expected = learning_columns(a / "episodes.csv")
    assert learning_columns(b / "episodes.csv") == expected
    assert learning_columns(c / "episodes.csv") == expected
    d = srdqn.train(TINY, tmp_path / "sets", sets=["budget.total_timesteps=1500"])
    assert json.loads((d / "summary.json").read_text())["steps"] == 1500
    # `out` from the config itself.
    e = srdqn.train(f'out = "{(tmp_path / "from_out_key").as_posix()}"\n' + TINY)
    assert e == tmp_path / "from_out_key" and (e / "summary.json").is_file()


def test_policy_act_matches_argmax_and_is_deterministic(tiny_run):
    policy = srdqn.load(tiny_run)
    assert policy.obs_shape == (114,)
    assert policy.action_names == ["up", "right", "down", "left"]
    assert policy.spec["name"].startswith("OfficeWorld")
    assert policy.config["seed"] == 3 and policy.config["env"]["name"] == "officeworld"
    assert "[env]" in policy.config_toml
    env = policy.make_env()
    obs, _ = env.reset(seed=0)
    batch = []
    for _ in range(50):
        q = policy.q_values(obs)
        assert q.dtype == np.float32 and q.shape == (4,)
        assert np.array_equal(q, policy.q_values(obs.copy()))
        a = policy.act(obs)
        assert isinstance(a, int) and a == int(np.argmax(q))
        batch.append(obs)
        obs, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            obs, _ = env.reset()
    qs = policy.q_values(np.stack(batch))
    assert qs.shape == (50, 4)
    assert np.array_equal(qs[7], policy.q_values(batch[7]))
    assert np.array_equal(policy.act(np.stack(batch)), np.argmax(qs, axis=1))
    # A float observation of the same values gives the same answer.
    assert np.array_equal(policy.q_values(batch[0].astype(np.float32)), policy.q_values(batch[0]))


def test_python_greedy_loop_matches_rust_evaluation(tiny_run):
    policy = srdqn.load(tiny_run)
    seeds = policy.eval_seeds()
    assert seeds == [srdqn.eval_seed(3, k) for k in range(3)]
    assert len(set(seeds)) == 3
    returns = policy.evaluate()
    row = last_eval(tiny_run / "evals.csv")
    assert int(row["step"]) == 2000
    assert np.isclose(np.mean(returns), float(row["mean_return"]))


def test_doorkey_policy_all_observation_modes(tmp_path):
    run = srdqn.train(DOORKEY, tmp_path / "dk")
    policy = srdqn.load(run)
    assert policy.obs_shape == (7, 7, 3)
    assert policy.action_names == ["left", "right", "forward", "pickup", "toggle"]
    flat = policy.make_env()
    image = policy.make_env(obs_mode="image")
    as_dict = policy.make_env(obs_mode="dict")
    for seed in range(5):
        o_flat, _ = flat.reset(seed=seed)
        o_image, _ = image.reset(seed=seed)
        o_dict, _ = as_dict.reset(seed=seed)
        assert o_flat.shape == (147,) and o_image.shape == (7, 7, 3)
        q = policy.q_values(o_flat)
        assert np.array_equal(q, policy.q_values(o_image))
        assert np.array_equal(q, policy.q_values(o_dict))
        assert policy.act(o_dict) == int(np.argmax(q))
    # Greedy returns and lengths from Python equal the run's final evaluation in Rust.
    env = policy.make_env()
    returns, lengths = [], []
    for s in policy.eval_seeds():
        obs, _ = env.reset(seed=s)
        total, n, done = 0.0, 0, False
        while not done:
            obs, r, terminated, truncated, _ = env.step(policy.act(obs))
            total, n, done = total + r, n + 1, terminated or truncated
        returns.append(total)
        lengths.append(n)
    row = last_eval(run / "evals.csv")
    assert np.isclose(np.mean(returns), float(row["mean_return"]))
    assert np.isclose(np.mean(lengths), float(row["mean_length"]))


def test_bad_observations_raise(tiny_run):
    policy = srdqn.load(tiny_run)
    with pytest.raises(ValueError, match="114"):
        policy.act(np.zeros(113, np.uint8))
    with pytest.raises(ValueError):
        policy.act(np.full(114, 300))
    with pytest.raises(ValueError, match="image"):
        policy.act({"direction": 0})
    with pytest.raises(FileNotFoundError):
        srdqn.load(tiny_run / "nothing-here")


def test_bad_config_key_names_key_and_line(tmp_path):
    bad = TINY.replace("learning_starts = 500", "learning_start = 500")
    with pytest.raises(srdqn.ConfigError) as e:
        srdqn.train(bad, tmp_path / "bad")
    assert "learning_start" in str(e.value) and ":10:" in str(e.value)
    assert (e.value.key, e.value.line, e.value.column) == ("agent.learning_start", 10, 1)
    assert isinstance(e.value, ValueError)
    with pytest.raises(srdqn.ConfigError, match="size") as e:
        srdqn.train({"env": {"name": "doorkey", "size": "big"}}, tmp_path / "bad")
    assert e.value.key == "env.size"
    # A semantic error has its key but no place; an override names itself as the source.
    with pytest.raises(srdqn.ConfigError) as e:
        srdqn.train(TINY, tmp_path / "bad", sets=["agent.gamma=2.0"])
    assert (e.value.key, e.value.line) == ("agent.gamma", None)
    with pytest.raises(srdqn.ConfigError) as e:
        srdqn.train(TINY, tmp_path / "bad", sets=["agent.gamma"])
    assert e.value.source == "override `agent.gamma`" and e.value.key is None
    path = tmp_path / "bad.toml"
    path.write_text(bad)
    with pytest.raises(srdqn.ConfigError, match="bad.toml"):
        srdqn.train(path, tmp_path / "bad")
    with pytest.raises(srdqn.ConfigError, match="total_timesteps"):
        srdqn.train(TINY, tmp_path / "bad", sets=["budget.total_timesteps=[1]"])
    with pytest.raises(OSError):
        srdqn.train(tmp_path / "missing.toml", tmp_path / "bad")
    with pytest.raises(ValueError, match="out"):
        srdqn.train(TINY)
    with pytest.raises(TypeError):
        srdqn.train(42, tmp_path / "bad")


def test_existing_run_needs_force(tiny_run, tmp_path):
    with pytest.raises(srdqn.RunError, match="already holds a run") as e:
        srdqn.train(TINY, tiny_run)
    assert e.value.kind == "exists"
    # The hint speaks Python, not the command line.
    assert "force=True" in str(e.value) and "--force" not in str(e.value)
    # A complete run cannot be resumed; a folder without one has nothing to resume.
    with pytest.raises(srdqn.RunError) as e:
        srdqn.train(out=tiny_run, resume=True)
    assert e.value.kind == "complete"
    with pytest.raises(srdqn.RunError) as e:
        srdqn.train(out=tmp_path / "empty", resume=True)
    assert e.value.kind == "no_checkpoint"
    copy = srdqn.train(TINY, tmp_path / "copy")
    before = (copy / "model.bin").read_bytes()
    srdqn.train(TINY, copy, seed=9, force=True)
    assert (copy / "model.bin").read_bytes() != before


LONG = """seed = 7
[env]
name = "officeworld"
[budget]
total_timesteps = 200000
[eval]
eval_freq = 50000
n_eval_episodes = 2
[agent]
learning_starts = 1000
buffer_size = 20000
"""


def test_ctrl_c_checkpoints_and_resume_completes_the_same_run(tmp_path):
    # Python installs its KeyboardInterrupt handler only if SIGINT was not ignored at start,
    # and a shell ignores SIGINT in the commands it starts in the background (`cmd &`): set
    # the handler this test is about, whatever the process inherited.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        ctrl_c_then_resume(tmp_path)
    finally:
        signal.signal(signal.SIGINT, previous)


def ctrl_c_then_resume(tmp_path):
    out = tmp_path / "interrupted"
    episodes = out / "episodes.csv"
    started = threading.Event()

    def interrupt_once_started():
        # The run has started once episodes.csv holds a row past its header.
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                if episodes.read_text().count("\n") >= 2:
                    break
            except OSError:
                pass
            time.sleep(0.005)
        started.set()
        os.kill(os.getpid(), signal.SIGINT)

    watcher = threading.Thread(target=interrupt_once_started, daemon=True)
    watcher.start()
    with pytest.raises(KeyboardInterrupt, match="resume=True"):
        srdqn.train(LONG, out)
    watcher.join()
    assert started.is_set()
    assert (out / "checkpoint" / "state.json").is_file()
    assert not (out / "summary.json").exists()
    # A checkpoint's network loads as a policy too.
    assert srdqn.load(out / "checkpoint").obs_shape == (114,)

    resumed = srdqn.train(out=out, resume=True)
    assert resumed == out
    reference = srdqn.train(LONG, tmp_path / "reference")
    assert learning_columns(out / "episodes.csv") == learning_columns(reference / "episodes.csv")
    assert (out / "evals.csv").read_bytes() == (reference / "evals.csv").read_bytes()
    assert (out / "model.bin").read_bytes() == (reference / "model.bin").read_bytes()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 200000


def test_training_releases_the_gil(tmp_path):
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        start = time.monotonic()
        srdqn.train(LONG.replace("200000", "60000"), tmp_path / "gil")
        end = time.monotonic()
    finally:
        stop.set()
        t.join()
    during = [x for x in ticks if start < x < end]
    # A thread holding the GIL for the whole run would leave no ticks during it.
    assert len(during) > 10


def test_folder_being_written_is_locked(tmp_path):
    out = tmp_path / "busy"
    errors = []

    def background():
        try:
            srdqn.train(LONG.replace("200000", "100000"), out)
        except BaseException as e:  # noqa: BLE001 (reported to the test below)
            errors.append(e)

    t = threading.Thread(target=background)
    t.start()
    deadline = time.monotonic() + 60
    while not (out / "episodes.csv").exists() and time.monotonic() < deadline:
        time.sleep(0.005)
    try:
        with pytest.raises(srdqn.RunError, match="another srdqn process") as e:
            srdqn.train(TINY, out, force=True)
        assert e.value.kind == "locked"
    finally:
        t.join()
    assert not errors
    assert (out / "summary.json").is_file()


WRAPPED = {
    # Two stacked views and the object memory: 2 × 49 + 6 cells of 3 entries.
    "stacked_views_and_memory": {
        "seed": 2,
        "env": {"name": "doorkey", "size": 5},
        "budget": {"total_timesteps": 2000},
        "eval": {"eval_freq": 2000, "n_eval_episodes": 4},
        "agent": {
            "learning_starts": 500,
            "buffer_size": 5000,
            "extensions": {"frame_stack": 2, "object_memory": True},
        },
    },
    # The same as configurations written before [agent.extensions] have it.
    "stacked_views_and_memory_under_env": {
        "seed": 2,
        "env": {"name": "doorkey", "size": 5, "frame_stack": 2, "object_memory": True},
        "budget": {"total_timesteps": 2000},
        "eval": {"eval_freq": 2000, "n_eval_episodes": 4},
        "agent": {"learning_starts": 500, "buffer_size": 5000},
    },
    # RM-DQN as its authors run it: the position, then the machine state; CRM.
    "reward_machine": {
        "seed": 4,
        "env": {"name": "officeworld", "observation": "position"},
        "budget": {"total_timesteps": 2000},
        "eval": {"eval_freq": 2000, "n_eval_episodes": 3},
        "agent": {"learning_starts": 500, "buffer_size": 5000},
        "reward_machine": {"crm": True},
    },
}


@pytest.mark.parametrize("name", sorted(WRAPPED))
def test_a_wrapped_run_loads_makes_its_environment_and_evaluates(tmp_path, name):
    from gymnasium.utils.env_checker import check_env

    run = srdqn.train(WRAPPED[name], tmp_path / name)
    policy = srdqn.load(run)
    row = last_eval(run / "evals.csv")
    # In Rust, on the run's own environment: the run's final evaluation.
    returns = policy.evaluate()
    assert len(returns) == policy.config["eval"]["n_eval_episodes"]
    assert np.isclose(np.mean(returns), float(row["mean_return"]))
    # From Python, through make_env: the same episodes.
    env = policy.make_env()
    assert isinstance(env, srdqn.envs.RunEnv)
    assert env.observation_space.shape == policy.obs_shape
    assert policy.play() == returns
    check_env(env, skip_render_check=True)
    # Layouts past the run's own, and ε-greedy episodes, are there too.
    held_out = policy.evaluate(2, first=10, epsilon=0.1)
    assert len(held_out) == 2
    # srdqn eval counts the same returns (a reward machine's share left out).
    cli = _cli()
    if cli is not None:
        import subprocess

        n = str(len(returns))
        out = subprocess.run(
            [str(cli), "eval", "--checkpoint", str(run), "--episodes", n, "--json"],
            capture_output=True, text=True, check=True,
        )
        summary = json.loads(out.stdout.strip().splitlines()[-1])
        assert np.isclose(summary["mean_return"], np.mean(returns)), out.stdout
        out = subprocess.run(
            [str(cli), "eval", "--checkpoint", str(run), "--layouts", "10..12", "--json",
             "--eval-epsilon", "0.1"],
            capture_output=True, text=True, check=True,
        )
        summary = json.loads(out.stdout.strip().splitlines()[-1])
        assert np.isclose(summary["mean_return"], np.mean(held_out)), out.stdout
    with pytest.raises(TypeError, match="render_mode"):
        policy.make_env(obs_mode="image")
    if name == "stacked_views_and_memory":
        assert int(np.prod(policy.obs_shape)) == (2 * 49 + 6) * 3
        rgb = srdqn.envs.RunEnv(policy.config_toml, render_mode="rgb_array")
        rgb.reset(seed=0)
        assert rgb.render().ndim == 3


ROOT = Path(__file__).resolve().parents[3]
SUMMARY_KEYS = [
    "steps", "episodes", "gradient_steps", "seconds", "steps_per_second", "wall_seconds",
    "final_eval_mean_return", "final_eval_success_rate", "final_eval_mean_discounted_return",
    "gamma", "method",
]
SHIPPED_CONFIGS = sorted((ROOT / "configs").glob("**/*.toml"))
# A tiny budget and short episodes, the rest of each shipped configuration as it is.
TINY_SETS = [
    "budget.total_timesteps=600",
    "eval.eval_freq=600",
    "eval.n_eval_episodes=2",
    "env.max_steps=60",
    "agent.learning_starts=200",
    "agent.buffer_size=1000",
]


def _cli():
    """The srdqn binary `cargo test` built beside this package, if there is one."""
    for profile in ("debug", "release"):
        path = ROOT / "target" / profile / "srdqn"
        if path.is_file():
            return path
    return None


@pytest.mark.parametrize("config", SHIPPED_CONFIGS, ids=lambda p: p.stem)
def test_every_shipped_config_trains_loads_and_evaluates_as_its_run_did(tmp_path, config):
    import subprocess

    run = srdqn.train(config, tmp_path / "run", sets=TINY_SETS)
    # summary.json's keys in the documented order, as `srdqn train` writes them.
    assert list(json.loads((run / "summary.json").read_text())) == SUMMARY_KEYS
    policy = srdqn.load(run)
    row = last_eval(run / "evals.csv")
    returns = policy.evaluate()
    assert np.isclose(np.mean(returns), float(row["mean_return"]))
    assert policy.play() == returns
    cli = _cli()
    if cli is not None:
        out = subprocess.run(
            [str(cli), "eval", "--checkpoint", str(run), "--episodes", "2", "--json"],
            capture_output=True,
            text=True,
            check=True,
        )
        summary = json.loads(out.stdout.strip().splitlines()[-1])
        assert np.isclose(summary["mean_return"], np.mean(returns)), out.stdout


def test_tensorboard_events_read_back_with_tensorboards_own_reader(tmp_path):
    """`tensorboard = true` writes scalars under SB3's names that TensorBoard's reader takes;
    each evaluation's mean reward is the one in evals.csv."""
    event_accumulator = pytest.importorskip(
        "tensorboard.backend.event_processing.event_accumulator"
    )
    run = srdqn.train("tensorboard = true\n" + TINY, tmp_path / "tb")
    acc = event_accumulator.EventAccumulator(str(run / "tensorboard"))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert {
        "rollout/ep_rew_mean",
        "rollout/ep_len_mean",
        "rollout/exploration_rate",
        "train/loss",
        "time/fps",
        "eval/mean_reward",
        "eval/success_rate",
        "eval/mean_discounted_reward",
    } <= tags, tags
    with open(run / "evals.csv", newline="") as f:
        evals = list(csv.DictReader(f))
    events = acc.Scalars("eval/mean_reward")
    assert [e.step for e in events] == [int(r["step"]) for r in evals]
    assert [e.value for e in events] == pytest.approx([float(r["mean_return"]) for r in evals])
    eps = acc.Scalars("rollout/exploration_rate")
    assert all(0.0 <= e.value <= 1.0 for e in eps) and eps[0].step < eps[-1].step


def test_load_the_best_model_and_a_snapshot(tmp_path):
    """`srdqn.load(run, model="best")` is the network of the best evaluation: it plays that
    evaluation's mean return again; snapshots load by file name."""
    run = srdqn.train("snapshot_freq = 1000\n" + TINY, tmp_path / "best")
    with open(run / "evals.csv", newline="") as f:
        best = max(float(r["mean_return"]) for r in csv.DictReader(f))
    n = srdqn.load(run).config["eval"]["n_eval_episodes"]
    assert np.isclose(np.mean(srdqn.load(run, model="best").evaluate(n)), best)
    snapshot = srdqn.load(run, model="snapshots/model_2000_steps.bin")
    final = srdqn.load(run)
    obs = np.zeros(final.obs_shape, dtype=np.uint8)
    assert np.array_equal(snapshot.q_values(obs), final.q_values(obs)), "2000 is the last step"
    with pytest.raises(OSError):
        srdqn.load(run, model="snapshots/model_7_steps.bin")


def test_a_finished_run_trained_further_is_the_longer_run_in_one_go(tmp_path):
    """`srdqn.train(out=run, resume=True, total_timesteps=N)` continues a complete run: the
    result equals the run of its new config.toml (N steps, the first budget's schedule) trained
    in one go."""
    text = 'keep_final = "full"\ncheckpoint_freq = 500\ncheckpoint_secs = 0\n' + TINY
    run = srdqn.train(text, tmp_path / "run")
    with pytest.raises(srdqn.RunError, match="total_timesteps"):
        srdqn.train(out=run, resume=True)
    srdqn.train(out=run, resume=True, total_timesteps=3000)
    assert json.loads((run / "summary.json").read_text())["steps"] == 3000
    once = srdqn.train(run / "config.toml", tmp_path / "once")
    assert learning_columns(run / "episodes.csv") == learning_columns(once / "episodes.csv")
    assert (run / "model.bin").read_bytes() == (once / "model.bin").read_bytes()
    with pytest.raises(ValueError, match="resume=True"):
        srdqn.train(TINY, tmp_path / "x", total_timesteps=3000)
