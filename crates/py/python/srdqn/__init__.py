"""SR-DQN from Python: Gymnasium environments and the ASP reasoner, stepped and solved in Rust.

- :class:`DoorKeyEnv`: MiniGrid's DoorKey (observations, rewards and dynamics identical to
  MiniGrid 3.2.0 on the same layout), with several keys as an option.
- :class:`OfficeWorldEnv`: OfficeWorld with every task of the paper.
- :class:`DoorKeyVectorEnv`, :class:`OfficeWorldVectorEnv`: N environments stepped in one call
  into NumPy arrays (Gymnasium's ``VectorEnv``, next-step autoreset).
- :class:`Reasoner`: clingo-compatible answers for stratified normal programs.
- :func:`train`: the Rust trainer (DQN, SR-DQN, RM-DQN) into a run folder, Ctrl-C safe;
  :func:`load`: a run's trained network as a :class:`Policy` (``act``, ``q_values``;
  ``weights`` and ``export``: its tensors for PyTorch or SB3, as NumPy arrays or safetensors).

Importing the package registers the environments with Gymnasium under the ``srdqn/``
namespace, e.g. ``gymnasium.make("srdqn/DoorKey-8x8-v0")`` (see :data:`ENV_IDS`).

Layouts come from the package's own seeded generator (PCG), not NumPy's: ``reset(seed=s)``
gives a different layout from MiniGrid's for the same ``s``, drawn from the same distribution.
"""

from srdqn._srdqn import AspError, ConfigError, Reasoner, RunError, __version__
from srdqn import _srdqn as native
from srdqn.envs import DoorKeyEnv, OfficeWorldEnv, OFFICE_TASKS, MISSION
from srdqn.vector import DoorKeyVectorEnv, OfficeWorldVectorEnv
from srdqn.registration import ENV_IDS, register_envs
from srdqn.training import Policy, eval_seed, load, train

register_envs()

__all__ = [
    "AspError",
    "ConfigError",
    "DoorKeyEnv",
    "DoorKeyVectorEnv",
    "ENV_IDS",
    "MISSION",
    "OFFICE_TASKS",
    "OfficeWorldEnv",
    "OfficeWorldVectorEnv",
    "Policy",
    "Reasoner",
    "RunError",
    "__version__",
    "eval_seed",
    "load",
    "native",
    "register_envs",
    "train",
]
