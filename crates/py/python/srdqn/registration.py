"""Gymnasium registration of the package's environments (done on ``import srdqn``)."""

from __future__ import annotations

from typing import List, Optional

import gymnasium as gym

from srdqn.envs import FAMILY_IDS, OFFICE_TASKS

#: Every registered id. Keyword arguments of :class:`srdqn.DoorKeyEnv` /
#: :class:`srdqn.OfficeWorldEnv` can be passed to ``gymnasium.make`` on top
#: (``observation="full"``, ``obs_mode="flat"``, ``actions="paper"``, ...).
ENV_IDS: List[str] = []

_DOORKEY = [(5, 1), (6, 1), (8, 1), (16, 1), (5, 2), (8, 2), (8, 4), (16, 2), (16, 4)]


def _register(
    registered_id: str, entry_point: str, vector_entry_point: Optional[str], **kwargs
) -> None:
    if registered_id not in gym.registry:
        gym.register(
            id=registered_id,
            entry_point=entry_point,
            vector_entry_point=vector_entry_point,
            kwargs=kwargs,
        )
    if registered_id not in ENV_IDS:
        ENV_IDS.append(registered_id)


def register_envs() -> None:
    """Registers ``srdqn/DoorKey-<size>x<size>[-<n>keys]-v0``, ``srdqn/DoorKey-v0`` (size and
    keys as keyword arguments), ``srdqn/OfficeWorld-<task>-v0`` and MiniGrid's family as
    ``srdqn/<id>`` (``srdqn/KeyCorridorS3R1-v0``, ...); idempotent."""
    doorkey = ("srdqn.envs:DoorKeyEnv", "srdqn.vector:DoorKeyVectorEnv")
    _register("srdqn/DoorKey-v0", *doorkey)
    for size, keys in _DOORKEY:
        suffix = "" if keys == 1 else f"-{keys}keys"
        _register(f"srdqn/DoorKey-{size}x{size}{suffix}-v0", *doorkey, size=size, n_keys=keys)
    office = ("srdqn.envs:OfficeWorldEnv", "srdqn.vector:OfficeWorldVectorEnv")
    for task in OFFICE_TASKS:
        _register(f"srdqn/OfficeWorld-{task}-v0", *office, task=task)
    for env_id in FAMILY_IDS:
        short = env_id.removeprefix("MiniGrid-")
        _register(f"srdqn/{short}", "srdqn.envs:MiniGridFamilyEnv", None, env_id=env_id)
