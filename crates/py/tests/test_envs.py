"""The Gymnasium environments: registration, check_env, spaces, seeding, rendering, errors."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import srdqn


@pytest.mark.parametrize("env_id", srdqn.ENV_IDS)
@pytest.mark.parametrize("render_mode", [None, "rgb_array", "ansi"])
def test_check_env_passes(env_id, render_mode):
    env = gym.make(env_id, render_mode=render_mode)
    check_env(env.unwrapped, skip_render_check=render_mode is None)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"observation": "full"},
        {"obs_mode": "image"},
        {"obs_mode": "flat"},
        {"actions": "paper"},
        {"size": 16, "n_keys": 6, "observation": "full", "obs_mode": "flat"},
    ],
)
def test_check_env_passes_on_options(kwargs):
    check_env(gym.make("srdqn/DoorKey-v0", **kwargs).unwrapped, skip_render_check=True)


def test_every_officeworld_task_is_registered():
    for task in srdqn.OFFICE_TASKS:
        assert f"srdqn/OfficeWorld-{task}-v0" in gym.registry


def test_spaces_are_minigrids():
    env = gym.make("srdqn/DoorKey-8x8-v0")
    space = env.observation_space
    assert isinstance(space, gym.spaces.Dict)
    assert space["image"] == gym.spaces.Box(0, 255, (7, 7, 3), np.uint8)
    assert space["direction"] == gym.spaces.Discrete(4)
    assert env.action_space == gym.spaces.Discrete(7)
    obs, info = env.reset(seed=3)
    assert obs["mission"] == srdqn.MISSION and info == {}
    assert obs["image"].dtype == np.uint8 and obs["image"].shape == (7, 7, 3)
    full = gym.make("srdqn/DoorKey-16x16-v0", observation="full")
    assert full.observation_space["image"].shape == (16, 16, 3)
    assert gym.make("srdqn/DoorKey-5x5-v0", obs_mode="flat").observation_space.shape == (147,)
    assert gym.make("srdqn/DoorKey-8x8-v0", actions="paper").action_space.n == 5


def test_seeded_resets_are_deterministic_and_unseeded_ones_continue():
    a, b = gym.make("srdqn/DoorKey-8x8-v0"), gym.make("srdqn/DoorKey-8x8-v0")
    grids = []
    for _ in range(2):
        oa, _ = a.reset(seed=7)
        ob, _ = b.reset(seed=7)
        assert np.array_equal(oa["image"], ob["image"])
        grids.append(a.unwrapped.core.grid())
    assert np.array_equal(grids[0], grids[1])
    layouts = {a.reset()[0]["image"].tobytes() + bytes(a.unwrapped.core.grid()) for _ in range(20)}
    assert len(layouts) > 10  # unseeded resets draw new layouts


def test_episode_ends_on_goal_with_minigrid_reward():
    # A hand-made 5x5: agent right beside the goal, facing it.
    grid = np.zeros((5, 5, 3), np.uint8)
    grid[:, :] = (1, 0, 0)
    grid[0, :] = grid[4, :] = grid[:, 0] = grid[:, 4] = (2, 5, 0)
    grid[3, 3] = (8, 1, 0)
    env = srdqn.DoorKeyEnv.from_layout(grid, (2, 3), 0)
    env.reset()
    _, reward, terminated, truncated, _ = env.step(2)
    assert terminated and not truncated
    assert reward == pytest.approx(1 - 0.9 * 1 / 250)


def test_truncation_at_max_steps():
    env = gym.make("srdqn/DoorKey-5x5-v0", max_steps=3)
    env.reset(seed=0)
    flags = [env.step(6)[3] for _ in range(3)]
    assert flags == [False, False, True]


def test_render_modes():
    env = gym.make("srdqn/DoorKey-8x8-v0", render_mode="rgb_array", tile_size=8)
    env.reset(seed=1)
    frame = env.render()
    assert frame.shape == (64, 64, 3) and frame.dtype == np.uint8 and frame.any()
    text = gym.make("srdqn/DoorKey-8x8-v0", render_mode="ansi")
    text.reset(seed=1)
    assert "G " in text.render() and "carrying: nothing" in text.render()
    office = gym.make("srdqn/OfficeWorld-PatrolABCD-v0", render_mode="rgb_array")
    office.reset()
    assert office.render().shape == (9 * 16, 12 * 16, 3)
    office_text = gym.make("srdqn/OfficeWorld-DeliverMail-v0", render_mode="ansi")
    office_text.reset()
    assert "@" in office_text.render()


def test_rendered_agent_points_its_heading():
    # MiniGrid's headings: 0 right, 1 down, 2 left, 3 up. Across the heading, the agent's
    # triangle is widest at the back of its cell (the base) and narrowest at the front (the
    # tip), as in MiniGrid and the CLI's GIFs.
    from srdqn.render import PALETTE

    tile = 16
    env = gym.make("srdqn/DoorKey-8x8-v0", render_mode="rgb_array", tile_size=tile)
    env.reset(seed=3)
    core = env.unwrapped.core
    seen = []
    for _ in range(4):
        frame = env.render()
        ax, ay = core.agent_pos
        red = np.all(frame[ay * tile : (ay + 1) * tile, ax * tile : (ax + 1) * tile] == PALETTE[0], axis=-1)
        direction = core.agent_dir
        # Red pixels per line across the heading, from the back of the cell to its front.
        per_column, per_row = red.sum(axis=0), red.sum(axis=1)
        lines = [per_column, per_row, per_column[::-1], per_row[::-1]][direction]
        lines = lines[lines > 0]
        assert lines[0] == lines.max() and lines[-1] == lines.min() and lines[0] > lines[-1], (
            direction,
            red.astype(int),
        )
        seen.append(direction)
        env.step(1)  # turn right: the next heading clockwise
    assert sorted(seen) == [0, 1, 2, 3]


def test_officeworld_deliver_coffee_by_hand():
    env = gym.make("srdqn/OfficeWorld-DeliverCoffee-v0")
    obs, _ = env.reset()
    assert obs.shape == (114,) and obs[1 * 12 + 2] == 1  # the paper's start (2, 1)
    # To the coffee at (8, 2) through the openings at y = 1, around the decorations (4, 1)
    # and (7, 1): right, up, right, right, down, right, up, right, right.
    core = env.unwrapped.core
    for a in [1, 0, 1, 1, 2, 1, 0, 1, 1]:
        obs, reward, terminated, truncated, _ = env.step(a)
    assert core.agent_pos == (8, 2) and core.has_coffee and not terminated
    assert obs[108] == 1


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: srdqn.DoorKeyEnv(size=4), "at least 5x5"),
        (lambda: srdqn.DoorKeyEnv(size=65), "at most 64x64"),
        (lambda: srdqn.DoorKeyEnv(n_keys=0), "n_keys is 0"),
        (lambda: srdqn.DoorKeyEnv(size=5, n_keys=3), "do not fit"),
        (lambda: srdqn.DoorKeyEnv(actions="all"), "actions"),
        (lambda: srdqn.DoorKeyEnv(observation="top"), "observation"),
        (lambda: srdqn.DoorKeyEnv(obs_mode="rgb"), "obs_mode"),
        (lambda: srdqn.DoorKeyEnv(render_mode="human"), "render_mode"),
        (lambda: srdqn.DoorKeyEnv(max_steps=0), "max_steps"),
        (lambda: srdqn.OfficeWorldEnv(task="Nap"), "task"),
        (lambda: srdqn.DoorKeyEnv.from_layout(np.ones((5, 5, 3), np.uint8), (2, 2), 0), "invalid for empty"),
        (lambda: srdqn.DoorKeyEnv.from_layout(np.ones((5, 5, 2), np.uint8), (2, 2), 0), "shape"),
    ],
)
def test_bad_configurations_raise_value_error(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_bad_actions_raise_and_do_not_crash():
    env = srdqn.DoorKeyEnv()
    with pytest.raises(RuntimeError, match="before the first reset"):
        env.core.step(0)
    env.reset(seed=0)
    for bad in (7, -1, 2**70):
        with pytest.raises((ValueError, OverflowError)):
            env.step(bad)
    with pytest.raises(gym.error.Error):
        env.reset(seed=-1)
    with pytest.raises(OverflowError):
        env.core.reset(-1)
    office = srdqn.OfficeWorldEnv()
    office.reset()
    with pytest.raises(ValueError, match="not in 0..4"):
        office.step(4)
    with pytest.raises(ValueError, match="outside"):
        office.core.blocked(12, 0, 0)


def test_minigrids_observation_wrappers_work_on_doorkey():
    """MiniGrid's FullyObsWrapper and RGBImgObsWrapper read ``width``, ``height``, ``grid``,
    ``agent_pos``, ``agent_dir``, ``highlight`` and ``get_frame`` of the environment: the
    full view they build equals ``observation="full"``'s, step for step."""
    wrappers = pytest.importorskip("minigrid.wrappers")
    full = wrappers.FullyObsWrapper(srdqn.envs.DoorKeyEnv(size=6))
    native = srdqn.envs.DoorKeyEnv(size=6, observation="full")
    assert full.observation_space["image"].shape == (6, 6, 3)
    obs, _ = full.reset(seed=11)
    expected, _ = native.reset(seed=11)
    rng = np.random.default_rng(0)
    for _ in range(60):
        assert np.array_equal(obs["image"], expected["image"])
        action = int(rng.integers(0, 7))
        obs, _, term, trunc, _ = full.step(action)
        expected, _, term2, trunc2, _ = native.step(action)
        assert (term, trunc) == (term2, trunc2)
        if term or trunc:
            break
    rgb = wrappers.RGBImgObsWrapper(
        srdqn.envs.DoorKeyEnv(size=6, render_mode="rgb_array", tile_size=8), tile_size=8
    )
    obs, _ = rgb.reset(seed=3)
    assert obs["image"].shape == rgb.observation_space["image"].shape == (48, 48, 3)
    assert np.array_equal(obs["image"], rgb.unwrapped.render())
    image = wrappers.ImgObsWrapper(full)
    assert image.reset(seed=11)[0].shape == (6, 6, 3)
