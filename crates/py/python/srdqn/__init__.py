"""SR-DQN from Python: Gymnasium environments and the ASP reasoner, stepped and solved in Rust.

- :class:`DoorKeyEnv`: MiniGrid's DoorKey (observations, rewards and dynamics identical to
  MiniGrid 3.2.0; with one key, MiniGrid's layout for each seed), with several keys as an
  option.
- :class:`MiniGridFamilyEnv`: MiniGrid's key/door/box/ball tasks (Unlock, UnlockPickup,
  BlockedUnlockPickup, KeyCorridor, ObstructedMaze-1Dl/1Dlh/1Dlhb), layouts and steps equal to
  MiniGrid 3.2.0's for the same seed.
- :class:`OfficeWorldEnv`: OfficeWorld with every task of the paper.
- :class:`DoorKeyVectorEnv`, :class:`OfficeWorldVectorEnv`: N environments stepped in one call
  into NumPy arrays (Gymnasium's ``VectorEnv``, next-step autoreset).
- :class:`Reasoner`: clingo-compatible answers for stratified normal programs;
  :class:`Advisor`: the learner's advisor over rule files (A_π, SR-Exploration's weights,
  SR-Exploitation's rescaled Q-values) for learners written in Python.
- :func:`train`: the Rust trainer (DQN, SR-DQN, RM-DQN) into a run folder, Ctrl-C safe, on
  the built-in environments or on your own Gymnasium environment (``env=``, with rules and a
  feature map in Python: :mod:`srdqn.external`; MiniGrid's map: :mod:`srdqn.minigrid`);
  :func:`load`: a run's trained network as a :class:`Policy` (``act``, ``q_values``;
  ``weights`` and ``export``: its tensors for PyTorch or SB3, as NumPy arrays or safetensors).

Importing the package registers the environments with Gymnasium under the ``srdqn/``
namespace, e.g. ``gymnasium.make("srdqn/DoorKey-8x8-v0")`` (see :data:`ENV_IDS`).

Layouts: ``reset(seed=s)`` draws from NumPy's generator as Gymnasium seeds MiniGrid, so a seed
gives MiniGrid's layout; only the multi-key DoorKey, which MiniGrid does not have (and
``DoorKeyEnv(layouts="srdqn")``), draws from the package's own generator.
"""

from srdqn._srdqn import Advisor, AspError, ConfigError, Reasoner, RunError, __version__
from srdqn import _srdqn as native
from srdqn.envs import (
    FAMILY_IDS,
    MISSION,
    OFFICE_TASKS,
    DoorKeyEnv,
    MiniGridFamilyEnv,
    OfficeWorldEnv,
)
from srdqn.vector import DoorKeyVectorEnv, OfficeWorldVectorEnv
from srdqn.registration import ENV_IDS, register_envs
from srdqn.training import Policy, eval_seed, load, train
from srdqn import external, minigrid

register_envs()

__all__ = [
    "Advisor",
    "AspError",
    "ConfigError",
    "DoorKeyEnv",
    "DoorKeyVectorEnv",
    "ENV_IDS",
    "FAMILY_IDS",
    "MISSION",
    "MiniGridFamilyEnv",
    "OFFICE_TASKS",
    "OfficeWorldEnv",
    "OfficeWorldVectorEnv",
    "Policy",
    "Reasoner",
    "RunError",
    "__version__",
    "eval_seed",
    "external",
    "load",
    "minigrid",
    "native",
    "register_envs",
    "train",
]
