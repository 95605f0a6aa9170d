"""The vector environments: batched stepping equals single environments, autoreset."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence

import srdqn


def test_make_vec_uses_the_native_vector_env():
    envs = gym.make_vec("srdqn/DoorKey-8x8-v0", num_envs=3)
    assert isinstance(envs.unwrapped, srdqn.DoorKeyVectorEnv)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    obs, info = envs.reset(seed=0)
    assert envs.observation_space.contains(obs)
    assert obs["image"].shape == (3, 7, 7, 3) and obs["direction"].shape == (3,)
    obs, rewards, terminated, truncated, info = envs.step(envs.action_space.sample())
    assert envs.observation_space.contains(obs)
    assert rewards.dtype == np.float64 and terminated.dtype == np.bool_


@pytest.mark.parametrize(
    "env_id, kwargs",
    [
        ("srdqn/DoorKey-5x5-v0", {}),
        ("srdqn/DoorKey-6x6-v0", {"observation": "full", "obs_mode": "flat", "max_steps": 40}),
        ("srdqn/DoorKey-8x8-2keys-v0", {"obs_mode": "image", "max_steps": 30}),
        ("srdqn/OfficeWorld-PatrolAB-v0", {"max_steps": 25}),
    ],
)
def test_vector_env_equals_sync_vector_env_with_autoreset(env_id, kwargs):
    """Our VectorEnv and Gymnasium's SyncVectorEnv over the same single environments (both
    next-step autoreset) agree on every array for many episodes of random actions."""
    n = 4
    ours = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **kwargs)
    o1, _ = ours.reset(seed=11)
    o2, _ = sync.reset(seed=11)
    assert data_equivalence(o1, o2)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(600):
        actions = rng.integers(0, ours.single_action_space.n, size=n)
        r1 = ours.step(actions)
        r2 = sync.step(actions)
        for a, b in zip(r1[:4], r2[:4]):
            assert data_equivalence(a, b)
        ends += int(np.sum(r1[2] | r1[3]))
    assert ends >= 4  # autoreset was exercised


def test_next_step_autoreset_contract():
    envs = srdqn.DoorKeyVectorEnv(num_envs=2, size=5, max_steps=2, obs_mode="image")
    envs.reset(seed=[1, 2])
    _, _, _, truncated, _ = envs.step([6, 6])
    assert not truncated.any()
    last, _, _, truncated, _ = envs.step([6, 6])
    assert truncated.all()
    # The next call resets instead of stepping: reward 0, flags off, a new episode's first
    # observation (what a fresh environment on the continued stream shows).
    first, rewards, terminated, truncated, _ = envs.step([2, 2])
    assert not (terminated.any() or truncated.any()) and (rewards == 0).all()
    single = srdqn.DoorKeyEnv(size=5, obs_mode="image")
    single.reset(seed=1)
    expected, _ = single.reset()
    assert np.array_equal(first[0], expected)


def test_copy_false_returns_the_buffers():
    envs = srdqn.OfficeWorldVectorEnv(num_envs=2, copy=False)
    a, _ = envs.reset(seed=0)
    b, *_ = envs.step([0, 1])
    assert a is b


def test_bad_batches_raise():
    envs = srdqn.DoorKeyVectorEnv(num_envs=2)
    envs.reset(seed=0)
    with pytest.raises(ValueError):
        envs.step([0, 0, 0])
    with pytest.raises(ValueError, match="not in 0..7"):
        envs.step([0, 9])
    with pytest.raises(ValueError, match="seeds"):
        envs.reset(seed=[1])
    with pytest.raises(ValueError, match="at least 1"):
        srdqn.DoorKeyVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="shape"):
        envs.core.reset([0, 0], np.zeros((2, 7, 7), np.uint8))
