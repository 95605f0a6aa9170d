"""Type stubs of the native core ``srdqn._srdqn`` (Rust, PyO3)."""

from typing import Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Fact = Union[str, Tuple[Union[str, int], ...]]
Facts = Union[str, Iterable[Fact]]

class AspError(ValueError):
    """A program the reasoner rejects; position of the first error, and every error."""

    file: Optional[str]
    line: Optional[int]
    col: Optional[int]
    message: Optional[str]
    diagnostics: List[Tuple[str, int, int, str]]

class Reasoner:
    """A stratified normal program in clingo's syntax, compiled once."""

    def __init__(
        self,
        program: str,
        inputs: Sequence[Tuple[str, int]] = (),
        filename: str = "<program>",
    ) -> None: ...
    def solve(self, facts: Optional[Facts] = None) -> Optional[List[str]]: ...
    def solve_tuples(
        self, facts: Optional[Facts] = None
    ) -> Optional[List[Tuple[Union[str, int], ...]]]: ...
    @property
    def infos(self) -> List[str]: ...
    @property
    def inputs(self) -> List[Tuple[str, int]]: ...
    def predicates(self) -> List[Tuple[str, int]]: ...

class DoorKey:
    """MiniGrid's DoorKey (several keys optional), stepped in Rust."""

    def __init__(
        self,
        size: int = 8,
        n_keys: int = 1,
        actions: str = "minigrid",
        observation: str = "partial",
        max_steps: Optional[int] = None,
        layouts: str = "minigrid",
    ) -> None: ...
    @staticmethod
    def from_layout(
        grid: npt.NDArray[np.uint8],
        agent_pos: Tuple[int, int],
        agent_dir: int,
        carrying: Optional[Tuple[int, int, int]] = None,
        actions: str = "minigrid",
        observation: str = "partial",
        max_steps: Optional[int] = None,
    ) -> "DoorKey": ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.uint8]: ...
    def step(self, action: int) -> Tuple[npt.NDArray[np.uint8], float, bool, bool]: ...
    def render(self) -> str: ...
    def grid(self) -> npt.NDArray[np.uint8]: ...
    @property
    def agent_pos(self) -> Tuple[int, int]: ...
    @property
    def agent_dir(self) -> int: ...
    @property
    def carrying(self) -> Optional[Tuple[int, int, int]]: ...
    @property
    def step_count(self) -> int: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def obs_shape(self) -> List[int]: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def labels(self) -> int: ...

_Cell = Tuple[int, int]

class OfficeWorld:
    """OfficeWorld (ISA's variant), stepped in Rust."""

    def __init__(
        self,
        task: str = "DeliverCoffee",
        map: Optional[int] = None,
        observation: str = "position_and_flags",
        max_steps: int = 250,
    ) -> None: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.uint8]: ...
    def step(self, action: int) -> Tuple[npt.NDArray[np.uint8], float, bool, bool]: ...
    def render(self) -> str: ...
    def blocked(self, x: int, y: int, action: int) -> bool: ...
    def map_cells(
        self,
    ) -> Tuple[_Cell, List[_Cell], _Cell, _Cell, List[_Cell], List[_Cell]]: ...
    @property
    def agent_pos(self) -> _Cell: ...
    @property
    def has_coffee(self) -> bool: ...
    @property
    def has_mail(self) -> bool: ...
    @property
    def visited(self) -> List[bool]: ...
    @property
    def step_count(self) -> int: ...
    @property
    def task(self) -> str: ...
    @property
    def obs_shape(self) -> List[int]: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def labels(self) -> int: ...

class VecEnv:
    """N environments of one configuration, stepped in one call into caller-owned arrays."""

    @staticmethod
    def doorkey(
        num_envs: int,
        size: int = 8,
        n_keys: int = 1,
        actions: str = "minigrid",
        observation: str = "partial",
        max_steps: Optional[int] = None,
        layouts: str = "minigrid",
    ) -> "VecEnv": ...
    @staticmethod
    def officeworld(
        num_envs: int,
        task: str = "DeliverCoffee",
        map: Optional[int] = None,
        observation: str = "position_and_flags",
        max_steps: int = 250,
    ) -> "VecEnv": ...
    @property
    def num_envs(self) -> int: ...
    @property
    def obs_shape(self) -> List[int]: ...
    @property
    def num_actions(self) -> int: ...
    def reset(
        self,
        seeds: Sequence[Optional[int]],
        obs: npt.NDArray[np.uint8],
        direction: Optional[npt.NDArray[np.int64]] = None,
    ) -> None: ...
    def step(
        self,
        actions: npt.NDArray[np.int64],
        obs: npt.NDArray[np.uint8],
        rewards: npt.NDArray[np.float64],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        direction: Optional[npt.NDArray[np.int64]] = None,
    ) -> None: ...

class RunError(RuntimeError):
    """A run could not be trained or read; ``kind`` names why: ``"locked"``, ``"exists"``,
    ``"complete"``, ``"no_checkpoint"``, ``"checkpoint"``, ``"interrupted"``, ``"output"`` or
    ``"train"``."""

    kind: str

class ConfigError(ValueError):
    """A configuration the run library rejects (the message names the source, line and key).

    ``key`` is the dotted key at fault (``"env.size"``, ``"agent.extensions.n_step"``, a section
    such as ``"reward_machine"``); ``source`` the file or text; ``line`` and ``column`` 1-based.
    Each is ``None`` where not known (a rule file that cannot be read has none)."""

    key: Optional[str]
    source: Optional[str]
    line: Optional[int]
    column: Optional[int]

def train(
    out: Optional[str],
    config_path: Optional[str] = None,
    config_text: Optional[str] = None,
    name: str = "<config>",
    sets: Sequence[str] = ...,
    force: bool = False,
    resume: bool = False,
    strict: bool = False,
    total_timesteps: Optional[int] = None,
    episodes: Optional[int] = None,
    world: Optional[object] = None,
) -> str:
    """Trains one run into ``out`` (``srdqn.train`` is the public entry); returns the folder.
    ``world``: a ``srdqn.external.World``, the user's own environment."""

def read_predicates(
    sources: Sequence[Tuple[str, str]],
) -> List[Tuple[str, int, str, int, int]]:
    """The predicates rule files ``(name, text)`` read and no rule defines: ``(name, arity,
    file, line, column)`` of the first read."""

class Advisor:
    """The learner's advisor over rule files, for a state given by its facts."""

    def __init__(
        self,
        sources: Sequence[Tuple[str, str]],
        action_names: Sequence[str],
        rho: float = 0.8,
        mode: str = "both",
    ) -> None: ...
    def suggested(self, facts: Iterable[Fact]) -> List[int]: ...
    def exploration_weights(self, facts: Iterable[Fact]) -> Optional[List[float]]: ...
    def rescaled_q(
        self, facts: Iterable[Fact], q: Sequence[float], epsilon: float
    ) -> List[float]: ...
    def reset(self) -> None: ...

class MiniGridFacts:
    """MiniGrid's feature map for ``minigrid`` observations (``image``, ``mission``)."""

    def __init__(self) -> None: ...
    def reset(self) -> None: ...
    def __call__(self, obs: dict, info: Optional[dict] = None) -> List[str]: ...

def eval_seed(seed: int, k: int) -> int:
    """The reset seed of evaluation episode ``k`` of a run with seed ``seed``."""

def json_to_toml(json: str) -> str:
    """TOML text of a JSON object (a config given as a dict)."""

class Policy:
    """A run's trained Q-network (``model.bin``, or a checkpoint's ``online.bin``)."""

    def __init__(self, run_dir: str) -> None: ...
    def q_values_batch(self, obs: npt.NDArray[np.uint8]) -> npt.NDArray[np.float32]:
        """``(n, obs_len)`` uint8 observations → ``(n, n_actions)`` float32 Q-values."""
    def env_kwargs(self) -> Tuple[str, dict]:
        """``("doorkey" | "officeworld", kwargs of DoorKeyEnv / OfficeWorldEnv)``."""
    def evaluate(
        self, n_episodes: int, first: int = 0, epsilon: float = 0.0
    ) -> List[Tuple[float, float, int]]:
        """Episodes ``first..first + n_episodes`` of the run's evaluation layouts on its own
        environment: ``(return, discounted_return, length)`` each."""
    @property
    def name(self) -> str: ...
    @property
    def obs_shape(self) -> List[int]: ...
    @property
    def obs_high(self) -> int: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def seed(self) -> int: ...
    @property
    def n_eval_episodes(self) -> int: ...
    @property
    def reward_machine(self) -> bool: ...
    @property
    def model_path(self) -> str: ...
    @property
    def config_toml(self) -> str: ...
    @property
    def config_json(self) -> str: ...

class BuiltEnv:
    """A run's environment built from its ``config.toml`` as training builds it."""

    def __init__(self, config_toml: str) -> None: ...
    @property
    def obs_shape(self) -> List[int]: ...
    @property
    def obs_highs(self) -> bytes: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def name(self) -> str: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.uint8]: ...
    def step(self, action: int) -> Tuple[npt.NDArray[np.uint8], float, bool, bool]: ...
    def render(self) -> str: ...
    def picture(self) -> npt.NDArray[np.uint8]: ...
