"""Gymnasium environments over the Rust cores: :class:`DoorKeyEnv`, :class:`MiniGridFamilyEnv`
and :class:`OfficeWorldEnv`."""

from __future__ import annotations

import string
from typing import Any, Optional, Tuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from srdqn import _srdqn as native
from srdqn import render as _render

#: MiniGrid's DoorKey mission string (the same for every layout).
MISSION = "use the key to open the door and then get to the goal"

#: The OfficeWorld tasks, as registered (``srdqn/OfficeWorld-<task>-v0``).
OFFICE_TASKS = (
    "DeliverCoffee",
    "DeliverMail",
    "DeliverCoffeeAndMail",
    "PatrolAB",
    "PatrolABC",
    "PatrolABCD",
)

OBS_MODES = ("dict", "image", "flat")


def _mission_space(max_length: int) -> spaces.Text:
    return spaces.Text(max_length=max_length, charset=string.ascii_lowercase + " ")


def doorkey_observation_space(
    image_shape: Tuple[int, ...], obs_mode: str, max_mission: int = len(MISSION)
) -> spaces.Space:
    """The observation space of a MiniGrid environment (DoorKey, the family) with images of
    ``image_shape`` in ``obs_mode``, missions of at most ``max_mission`` characters."""
    image = spaces.Box(low=0, high=255, shape=image_shape, dtype=np.uint8)
    if obs_mode == "dict":
        return spaces.Dict(
            {
                "image": image,
                "direction": spaces.Discrete(4),
                "mission": _mission_space(max_mission),
            }
        )
    if obs_mode == "image":
        return image
    if obs_mode == "flat":
        return spaces.Box(low=0, high=255, shape=(int(np.prod(image_shape)),), dtype=np.uint8)
    raise ValueError(f"obs_mode {obs_mode!r}: expected one of {OBS_MODES}")


def _check_render_mode(render_mode: Optional[str], modes) -> None:
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"render_mode {render_mode!r}: expected None or one of {modes}")


class _MiniGridCore(gym.Env):
    """What DoorKey and the family share over a native MiniGrid core: MiniGrid's observation
    modes, Gymnasium's seeding, rendering and the accessors MiniGrid's wrappers read. A
    subclass sets ``core``, ``obs_mode``, ``render_mode``, ``tile_size`` and ``_seeded`` and
    has a ``mission``."""

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 10}

    def _obs(self, image: np.ndarray):
        if self.obs_mode == "dict":
            return {
                "image": image,
                "direction": int(self.core.agent_dir),
                "mission": self.mission,
            }
        if self.obs_mode == "image":
            return image
        return image.reshape(-1)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Gymnasium's reset: ``seed`` reseeds the generator, ``None`` continues its stream
        (the first reset without a seed draws one from ``self.np_random``)."""
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63 - 1))
        self._seeded = True
        image = self.core.reset(seed)
        return self._obs(image), {}

    def step(self, action):
        image, reward, terminated, truncated = self.core.step(int(action))
        return self._obs(image), float(reward), bool(terminated), bool(truncated), {}

    def render(self):
        """``"ansi"``: the text rendering; ``"rgb_array"``: a ``(H*tile, W*tile, 3)`` image."""
        if self.render_mode == "ansi":
            return self.core.render()
        if self.render_mode == "rgb_array":
            return _render.doorkey_rgb(self.core, self.tile_size)
        return None

    # MiniGrid-style accessors, for code written against MiniGridEnv.
    @property
    def agent_pos(self) -> Tuple[int, int]:
        """The agent's ``(x, y)``, x right, y down."""
        return self.core.agent_pos

    @property
    def agent_dir(self) -> int:
        """The agent's heading: 0 right, 1 down, 2 left, 3 up."""
        return self.core.agent_dir

    @property
    def step_count(self) -> int:
        """Steps taken in this episode."""
        return self.core.step_count

    @property
    def max_steps(self) -> int:
        """The step limit."""
        return self.core.max_steps

    # What MiniGrid's wrappers read of ``env.unwrapped`` (``FullyObsWrapper``,
    # ``RGBImgObsWrapper``, ``RGBImgPartialObsWrapper`` aside: it needs the agent's view).
    @property
    def width(self) -> int:
        """The grid's width, walls included."""
        return self.core.width

    @property
    def height(self) -> int:
        """The grid's height, walls included."""
        return self.core.height

    @property
    def grid(self) -> "_Grid":
        """The world without the agent, as MiniGrid's ``env.grid``: ``grid.encode()``."""
        return _Grid(self.core)

    #: MiniGrid's ``highlight`` (``get_frame`` does not shade the agent's view).
    highlight = True

    def get_frame(self, highlight: bool = True, tile_size: int = 32, agent_pov: bool = False):
        """The world as an ``(height*tile_size, width*tile_size, 3)`` image, as MiniGrid's
        ``get_frame`` (``highlight`` and ``agent_pov`` are not supported: the whole world is
        drawn, unshaded)."""
        if agent_pov:
            raise NotImplementedError("get_frame(agent_pov=True): the agent's view is not drawn")
        return _render.doorkey_rgb(self.core, int(tile_size))


class DoorKeyEnv(_MiniGridCore):
    """MiniGrid's ``DoorKeyEnv`` stepped in Rust, optionally with several keys.

    Args:
        size: grid side, walls included (MiniGrid's ``size``), 5 to 64.
        n_keys: keys of distinct colours; one opens the door (1 is MiniGrid's DoorKey).
        actions: ``"minigrid"`` (all seven actions, MiniGrid's ids) or ``"paper"`` (left,
            right, forward, pickup, toggle).
        observation: ``"partial"`` (the 7x7 egocentric view, MiniGrid's ``image``) or
            ``"full"`` (the whole grid with the agent, as MiniGrid's ``FullyObsWrapper``).
        obs_mode: ``"dict"`` (MiniGrid's ``{"image", "direction", "mission"}``), ``"image"``
            (the image alone, as ``ImgObsWrapper``) or ``"flat"`` (the image flattened).
        max_steps: step limit; ``None`` is MiniGrid's ``10 * size**2``.
        render_mode: ``None``, ``"rgb_array"`` or ``"ansi"``.
        tile_size: pixels per cell for ``"rgb_array"``.

        layouts: ``"minigrid"``: with one key, ``reset(seed=s)`` builds the layout MiniGrid
            builds for ``s`` (NumPy's generator, seeded as Gymnasium seeds it); several keys
            (which MiniGrid does not have) use the package's own generator. ``"srdqn"``: the
            package's generator for every layout (the same distribution; the layouts of runs
            recorded before MiniGrid's were matched).

    To replay a recorded MiniGrid episode from its world, build the environment from its
    layout with :meth:`from_minigrid` or :meth:`from_layout`.
    """

    def __init__(
        self,
        size: int = 8,
        n_keys: int = 1,
        actions: str = "minigrid",
        observation: str = "partial",
        obs_mode: str = "dict",
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        tile_size: int = 16,
        layouts: str = "minigrid",
        *,
        _core: Optional[native.DoorKey] = None,
    ):
        _check_render_mode(render_mode, self.metadata["render_modes"])
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode {obs_mode!r}: expected one of {OBS_MODES}")
        self.core = _core if _core is not None else native.DoorKey(
            size, n_keys, actions, observation, max_steps, layouts
        )
        self.obs_mode = obs_mode
        self.render_mode = render_mode
        self.tile_size = int(tile_size)
        self.observation_space = doorkey_observation_space(tuple(self.core.obs_shape), obs_mode)
        self.action_space = spaces.Discrete(len(self.core.action_names))
        self.mission = MISSION
        self._seeded = False

    @classmethod
    def from_layout(
        cls,
        grid: np.ndarray,
        agent_pos: Tuple[int, int],
        agent_dir: int,
        carrying: Optional[Tuple[int, int, int]] = None,
        *,
        actions: str = "minigrid",
        observation: str = "partial",
        obs_mode: str = "dict",
        max_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
        tile_size: int = 16,
    ) -> "DoorKeyEnv":
        """An environment that starts every episode from an explicit world.

        ``grid`` is ``(width, height, 3)`` ``uint8`` in MiniGrid's encoding, indexed
        ``[x, y]`` (``minigrid_env.grid.encode()``), without the agent; ``carrying`` is the
        carried key's ``(object, colour, state)`` codes. Raises ``ValueError`` for a world
        DoorKey cannot run (no goal, agent in a wall, unknown codes, ...).
        """
        core = native.DoorKey.from_layout(
            np.ascontiguousarray(grid, dtype=np.uint8),
            (int(agent_pos[0]), int(agent_pos[1])),
            int(agent_dir),
            None if carrying is None else tuple(int(c) for c in carrying),
            actions,
            observation,
            max_steps,
        )
        return cls(
            obs_mode=obs_mode, render_mode=render_mode, tile_size=tile_size, _core=core
        )

    @classmethod
    def from_minigrid(cls, minigrid_env: gym.Env, **kwargs: Any) -> "DoorKeyEnv":
        """An environment on the current world of a (reset) MiniGrid environment: its grid,
        the agent's pose, what it carries and its step limit. ``kwargs`` as
        :meth:`from_layout`."""
        env = minigrid_env.unwrapped
        carrying = None if env.carrying is None else tuple(int(c) for c in env.carrying.encode())
        kwargs.setdefault("max_steps", int(env.max_steps))
        return cls.from_layout(
            env.grid.encode(), tuple(env.agent_pos), int(env.agent_dir), carrying, **kwargs
        )


class _Grid:
    """The part of MiniGrid's ``Grid`` that its wrappers use."""

    def __init__(self, core):
        self._core = core

    @property
    def width(self) -> int:
        return self._core.width

    @property
    def height(self) -> int:
        return self._core.height

    def encode(self, vis_mask=None) -> np.ndarray:
        """``(width, height, 3)`` ``uint8``, MiniGrid's object, colour and state codes, indexed
        ``[x, y]``, without the agent (``vis_mask`` is not supported)."""
        if vis_mask is not None:
            raise NotImplementedError("Grid.encode(vis_mask=...)")
        return np.array(self._core.grid(), dtype=np.uint8)


#: MiniGrid's key/door/box/ball ids that :class:`MiniGridFamilyEnv` runs, as MiniGrid names
#: them (registered as ``srdqn/<id without the MiniGrid- prefix>``).
FAMILY_IDS = tuple(native.MiniGridFamily.ids())


class MiniGridFamilyEnv(_MiniGridCore):
    """One of MiniGrid's key/door/box/ball tasks stepped in Rust, exact to MiniGrid 3.2.0:
    ``reset(seed=s)`` builds MiniGrid's layout for ``s`` and every step equals MiniGrid's
    (boxes that hold keys, balls, drop, one carried object, MiniGrid's rewards and limits).

    Args:
        env_id: one of :data:`FAMILY_IDS`, e.g. ``"MiniGrid-KeyCorridorS3R1-v0"``.
        actions: ``"minigrid"`` (all seven actions, MiniGrid's ids) or ``"paper"`` (left,
            right, forward, pickup, toggle; no drop, so the pickup tasks cannot be solved).
        obs_mode: ``"dict"`` (MiniGrid's ``{"image", "direction", "mission"}``), ``"image"``
            or ``"flat"``.
        render_mode: ``None``, ``"rgb_array"`` or ``"ansi"``.
        tile_size: pixels per cell for ``"rgb_array"``.
    """

    def __init__(
        self,
        env_id: str = "MiniGrid-Unlock-v0",
        actions: str = "minigrid",
        obs_mode: str = "dict",
        render_mode: Optional[str] = None,
        tile_size: int = 16,
    ):
        _check_render_mode(render_mode, self.metadata["render_modes"])
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode {obs_mode!r}: expected one of {OBS_MODES}")
        self.core = native.MiniGridFamily(env_id, actions)
        self.obs_mode = obs_mode
        self.render_mode = render_mode
        self.tile_size = int(tile_size)
        # Missions are at most 23 characters ("pick up the purple ball"); 64 leaves room.
        self.observation_space = doorkey_observation_space(
            tuple(self.core.obs_shape), obs_mode, max_mission=64
        )
        self.action_space = spaces.Discrete(len(self.core.action_names))
        self._seeded = False

    @property
    def mission(self) -> str:
        """MiniGrid's mission string for the current layout."""
        return self.core.mission


class _CoreSteps:
    """Gymnasium's reset and step over a native core whose ``reset(seed)`` returns the
    observation and ``step(action)`` returns ``(obs, reward, terminated, truncated)``."""

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        return self.core.reset(seed), {}

    def step(self, action):
        obs, reward, terminated, truncated = self.core.step(int(action))
        return obs, float(reward), bool(terminated), bool(truncated), {}


class OfficeWorldEnv(_CoreSteps, gym.Env):
    """OfficeWorld (Toro Icarte et al., ISA's variant) stepped in Rust.

    Args:
        task: one of :data:`OFFICE_TASKS`.
        map: ``None`` for the paper's map, an int to draw a random map (ISA's rules) from it;
            the map is fixed for the environment's life, so ``reset(seed=...)`` changes nothing.
        observation: ``"position_and_flags"`` (one-hot cell, 108 entries, then coffee, mail,
            visited A-D) or ``"position"`` (the one-hot alone).
        max_steps: step limit (250, ISA's episode length).
        render_mode: ``None``, ``"rgb_array"`` or ``"ansi"``.
        tile_size: pixels per cell for ``"rgb_array"``.

    Actions: 0 up, 1 right, 2 down, 3 left. The map is fixed: ``reset(seed=...)`` only seeds
    ``self.np_random``.
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 10}

    def __init__(
        self,
        task: str = "DeliverCoffee",
        map: Optional[int] = None,
        observation: str = "position_and_flags",
        max_steps: int = 250,
        render_mode: Optional[str] = None,
        tile_size: int = 16,
    ):
        _check_render_mode(render_mode, self.metadata["render_modes"])
        self.core = native.OfficeWorld(task, map, observation, max_steps)
        self.render_mode = render_mode
        self.tile_size = int(tile_size)
        self.observation_space = spaces.Box(
            low=0, high=1, shape=tuple(self.core.obs_shape), dtype=np.uint8
        )
        self.action_space = spaces.Discrete(len(self.core.action_names))

    def render(self):
        """``"ansi"``: the text rendering; ``"rgb_array"``: a ``(9*tile, 12*tile, 3)`` image."""
        if self.render_mode == "ansi":
            return self.core.render()
        if self.render_mode == "rgb_array":
            return _render.office_rgb(self.core, self.tile_size)
        return None


class RunEnv(_CoreSteps, gym.Env):
    """The environment a run trained on, built from its ``config.toml`` as training builds it:
    stacked views (``[agent.extensions] frame_stack``), the object memory
    (``[agent.extensions] object_memory``) and a
    reward machine's one-hot state (RM-DQN) included, so its observations are exactly those
    the run's network takes. Rewards are the environment's own (a reward machine's share is
    left out, as evaluations count it).

    Args:
        config_toml: a run's ``config.toml`` text (``Policy.config_toml``).
        render_mode: ``None``, ``"rgb_array"`` (the MiniGrid-style picture of ``srdqn eval
            --gif``) or ``"ansi"``.

    :meth:`srdqn.Policy.make_env` returns one for runs that this package's other classes do
    not make on their own.
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 10}

    def __init__(self, config_toml: str, render_mode: Optional[str] = None):
        _check_render_mode(render_mode, self.metadata["render_modes"])
        self.core = native.BuiltEnv(config_toml)
        self.render_mode = render_mode
        highs = np.frombuffer(self.core.obs_highs, dtype=np.uint8).reshape(tuple(self.core.obs_shape))
        self.observation_space = spaces.Box(
            low=0, high=highs, shape=tuple(self.core.obs_shape), dtype=np.uint8
        )
        self.action_space = spaces.Discrete(len(self.core.action_names))

    def render(self):
        """``"ansi"``: the text rendering; ``"rgb_array"``: the picture."""
        if self.render_mode == "ansi":
            return self.core.render()
        if self.render_mode == "rgb_array":
            return self.core.picture()
        return None
