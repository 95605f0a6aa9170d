"""Vector environments: N environments stepped in one call into NumPy arrays.

:class:`DoorKeyVectorEnv` and :class:`OfficeWorldVectorEnv` are ``gymnasium.vector.VectorEnv``
s whose sub-environments live in Rust; one :meth:`step` steps all of them, writing into arrays
allocated once (no per-environment Python call, copy or array).

**Autoreset** is Gymnasium's next-step mode (``metadata["autoreset_mode"]`` is
``AutoresetMode.NEXT_STEP``), as ``SyncVectorEnv``'s default: the step on which a
sub-environment's episode ends returns that episode's last observation with its reward and
``terminated``/``truncated``; on the *next* call that sub-environment is reset instead of
stepped (its action is ignored) and reports the first observation of the new episode, reward
0, ``terminated = truncated = False``. Reset sub-environments continue their own generator
streams, so a vector run is a pure function of the seeds given to :meth:`reset`.

``reset(seed=s)`` seeds sub-environment ``i`` with ``s + i`` (as ``SyncVectorEnv``); a list
seeds each one. With ``copy=True`` (the default) the returned arrays are fresh each call;
with ``copy=False`` they are the vector environment's own buffers, overwritten by the next
call.
"""

from __future__ import annotations

from typing import List, Optional, Sequence, Union

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from srdqn import _srdqn as native
from srdqn.envs import MISSION, OBS_MODES, doorkey_observation_space


class _NativeVectorEnv(VectorEnv):
    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def _setup(self, core, single_observation_space, copy: bool, render_mode) -> None:
        if render_mode is not None:
            raise ValueError("the vector environments do not render: use render_mode=None")
        self.core = core
        self.num_envs = core.num_envs
        self.copy = copy
        self.render_mode = None
        self.single_observation_space = single_observation_space
        self.single_action_space = spaces.Discrete(core.num_actions)
        self.observation_space = batch_space(single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n = self.num_envs
        self._image = np.zeros((n, *core.obs_shape), dtype=np.uint8)
        self._rewards = np.zeros(n, dtype=np.float64)
        self._terminated = np.zeros(n, dtype=np.bool_)
        self._truncated = np.zeros(n, dtype=np.bool_)
        self._seeded = False

    def _seeds(self, seed: Union[int, Sequence[Optional[int]], None]) -> List[Optional[int]]:
        n = self.num_envs
        if seed is None:
            if self._seeded:
                return [None] * n
            rng = np.random.default_rng()
            return [int(s) for s in rng.integers(0, 2**63 - 1, size=n)]
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(n)]
        seeds = [None if s is None else int(s) for s in seed]
        if len(seeds) != n:
            raise ValueError(f"{len(seeds)} seeds given for {n} environments")
        return seeds

    def _observation(self):
        raise NotImplementedError

    def _direction(self):
        return None

    def reset(self, *, seed=None, options: Optional[dict] = None):
        """Resets every sub-environment; returns ``(observations, {})``."""
        seeds = self._seeds(seed)
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        self._seeded = True
        self.core.reset(seeds, self._image, self._direction())
        return self._observation(), {}

    def step(self, actions):
        """Steps every sub-environment (see the module documentation on autoreset)."""
        actions = np.ascontiguousarray(actions, dtype=np.int64).reshape(self.num_envs)
        self.core.step(
            actions, self._image, self._rewards, self._terminated, self._truncated,
            self._direction(),
        )
        if self.copy:
            rewards, terminated, truncated = (
                self._rewards.copy(), self._terminated.copy(), self._truncated.copy(),
            )
        else:
            rewards, terminated, truncated = self._rewards, self._terminated, self._truncated
        return self._observation(), rewards, terminated, truncated, {}

    def render(self):
        return None


class DoorKeyVectorEnv(_NativeVectorEnv):
    """``num_envs`` DoorKeys (the arguments of :class:`srdqn.DoorKeyEnv`) as one
    ``VectorEnv``; observations batched as ``batch_space`` of the single space: for
    ``obs_mode="dict"``, ``{"image": (N, 7, 7, 3) uint8, "direction": (N,) int64,
    "mission": tuple of N str}``."""

    def __init__(
        self,
        num_envs: int = 1,
        size: int = 8,
        n_keys: int = 1,
        actions: str = "minigrid",
        observation: str = "partial",
        obs_mode: str = "dict",
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        copy: bool = True,
        layouts: str = "minigrid",
    ):
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode {obs_mode!r}: expected one of {OBS_MODES}")
        core = native.VecEnv.doorkey(
            num_envs, size, n_keys, actions, observation, max_steps, layouts
        )
        self.obs_mode = obs_mode
        single = doorkey_observation_space(tuple(core.obs_shape), obs_mode)
        self._setup(core, single, copy, render_mode)
        self._dir = np.zeros(self.num_envs, dtype=np.int64)
        self._mission = (MISSION,) * self.num_envs

    def _direction(self):
        return self._dir if self.obs_mode == "dict" else None

    def _observation(self):
        image = self._image.copy() if self.copy else self._image
        if self.obs_mode == "dict":
            direction = self._dir.copy() if self.copy else self._dir
            return {"image": image, "direction": direction, "mission": self._mission}
        if self.obs_mode == "flat":
            return image.reshape(self.num_envs, -1)
        return image


class OfficeWorldVectorEnv(_NativeVectorEnv):
    """``num_envs`` OfficeWorlds (the arguments of :class:`srdqn.OfficeWorldEnv`) as one
    ``VectorEnv``; observations ``(N, 114)`` (or ``(N, 108)``) uint8."""

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "DeliverCoffee",
        map: Optional[int] = None,
        observation: str = "position_and_flags",
        max_steps: int = 250,
        render_mode: Optional[str] = None,
        copy: bool = True,
    ):
        core = native.VecEnv.officeworld(num_envs, task, map, observation, max_steps)
        single = spaces.Box(low=0, high=1, shape=tuple(core.obs_shape), dtype=np.uint8)
        self._setup(core, single, copy, render_mode)

    def _observation(self):
        return self._image.copy() if self.copy else self._image
