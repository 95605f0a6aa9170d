"""Differential test against MiniGrid 3.2.0: on the same layouts and the same random actions,
our DoorKey gives identical observations (image, direction, mission), rewards, terminated and
truncated at every step.

Layouts: with one key, ``reset(seed=s)`` builds MiniGrid's own layout for ``s``
(``test_reset_with_a_seed_builds_minigrids_layout``). The episodes below start ours from
MiniGrid's world as read back (:meth:`srdqn.DoorKeyEnv.from_minigrid`), which also covers the
full observation; from there on both are stepped independently.
"""

import numpy as np
import pytest

minigrid = pytest.importorskip("minigrid")
from minigrid.envs import DoorKeyEnv as MiniGridDoorKey  # noqa: E402
from minigrid.wrappers import FullyObsWrapper  # noqa: E402

import srdqn  # noqa: E402

# (size, observation, episodes): 300 episodes in all.
CASES = [(5, "partial", 120), (6, "partial", 60), (8, "partial", 60), (5, "full", 30), (8, "full", 30)]


def _biased_actions(rng, n):
    # Mostly forward/turns with some pickup/toggle/drop/done, so that keys are picked up,
    # doors opened and goals reached well within the episodes.
    return rng.choice(7, size=n, p=[0.2, 0.2, 0.35, 0.1, 0.03, 0.1, 0.02])


@pytest.mark.parametrize("size, observation, episodes", CASES)
def test_identical_to_minigrid(size, observation, episodes):
    reference = MiniGridDoorKey(size=size)
    if observation == "full":
        reference = FullyObsWrapper(reference)
    rng = np.random.default_rng(size * 100 + len(observation))
    steps = goals = truncations = pickups = 0
    for episode in range(episodes):
        ref_obs, _ = reference.reset(seed=1000 * size + episode)
        ours = srdqn.DoorKeyEnv.from_minigrid(reference, observation=observation)
        obs, _ = ours.reset()
        assert np.array_equal(obs["image"], ref_obs["image"]), f"episode {episode}: reset image"
        assert obs["direction"] == ref_obs["direction"]
        assert obs["mission"] == ref_obs["mission"]
        done = False
        for action in _biased_actions(rng, ours.max_steps):
            ref_obs, ref_r, ref_term, ref_trunc, _ = reference.step(int(action))
            obs, r, term, trunc, _ = ours.step(int(action))
            where = f"episode {episode}, step {ours.step_count}, action {action}"
            assert np.array_equal(obs["image"], ref_obs["image"]), where
            assert obs["direction"] == ref_obs["direction"], where
            assert r == ref_r, where
            assert (term, trunc) == (ref_term, ref_trunc), where
            assert ours.agent_pos == tuple(int(v) for v in reference.unwrapped.agent_pos), where
            pickups += int(action == 3 and ours.core.carrying is not None)
            steps += 1
            if term or trunc:
                goals += int(term)
                truncations += int(trunc)
                done = True
                break
        assert done
    # The comparison covered the interesting events, not only wandering.
    assert goals > 0 and truncations > 0 and pickups > 0, (steps, goals, truncations, pickups)


@pytest.mark.parametrize("size", [5, 6, 8, 16])
def test_reset_with_a_seed_builds_minigrids_layout(size):
    reference = MiniGridDoorKey(size=size)
    ours = srdqn.DoorKeyEnv(size=size)
    other = srdqn.DoorKeyEnv(size=size, layouts="srdqn")
    differ = 0
    for seed in range(200):
        ref_obs, _ = reference.reset(seed=seed)
        obs, _ = ours.reset(seed=seed)
        where = f"DoorKey-{size}x{size} seed {seed}"
        assert np.array_equal(ours.grid.encode(), reference.unwrapped.grid.encode()), where
        assert ours.agent_pos == tuple(int(v) for v in reference.unwrapped.agent_pos), where
        assert obs["direction"] == ref_obs["direction"], where
        assert np.array_equal(obs["image"], ref_obs["image"]), where
        other.reset(seed=seed)
        differ += int(not np.array_equal(other.grid.encode(), ours.grid.encode()))
    # The package's own generator lays out other worlds for the same seeds.
    assert differ > 100, differ
    with pytest.raises(ValueError, match="layouts"):
        srdqn.DoorKeyEnv(layouts="numpy")


FAMILY = [
    "MiniGrid-Unlock-v0",
    "MiniGrid-UnlockPickup-v0",
    "MiniGrid-BlockedUnlockPickup-v0",
    "MiniGrid-KeyCorridorS3R1-v0",
    "MiniGrid-KeyCorridorS3R2-v0",
    "MiniGrid-KeyCorridorS3R3-v0",
    "MiniGrid-KeyCorridorS4R3-v0",
    "MiniGrid-KeyCorridorS5R3-v0",
    "MiniGrid-KeyCorridorS6R3-v0",
    "MiniGrid-ObstructedMaze-1Dl-v0",
    "MiniGrid-ObstructedMaze-1Dlh-v0",
    "MiniGrid-ObstructedMaze-1Dlhb-v0",
]


def test_the_family_ids_are_minigrids_own():
    assert srdqn.FAMILY_IDS == tuple(FAMILY)


@pytest.mark.parametrize("env_id", FAMILY)
def test_family_env_equals_minigrid_seed_for_seed_and_step_for_step(env_id):
    import gymnasium as gym

    reference = gym.make(env_id)
    ours = gym.make("srdqn/" + env_id.removeprefix("MiniGrid-"))
    rng = np.random.default_rng(len(env_id))
    steps = rewarded = 0
    for seed in range(8):
        ref_obs, _ = reference.reset(seed=seed)
        obs, _ = ours.reset(seed=seed)
        where = f"{env_id} seed {seed}"
        assert np.array_equal(ours.unwrapped.grid.encode(), reference.unwrapped.grid.encode()), where
        assert obs["mission"] == ref_obs["mission"], where
        assert obs["direction"] == ref_obs["direction"], where
        assert np.array_equal(obs["image"], ref_obs["image"]), where
        for action in rng.choice(7, size=300, p=[0.2, 0.2, 0.3, 0.1, 0.08, 0.1, 0.02]):
            ref_obs, ref_r, ref_term, ref_trunc, _ = reference.step(int(action))
            obs, r, term, trunc, _ = ours.step(int(action))
            at = f"{where} step {ours.unwrapped.step_count} action {action}"
            assert np.array_equal(obs["image"], ref_obs["image"]), at
            assert obs["direction"] == ref_obs["direction"], at
            assert r == ref_r and (term, trunc) == (ref_term, ref_trunc), at
            steps += 1
            rewarded += int(r > 0)
            if term or trunc:
                break
    assert steps > 500, steps
