"""Training runs and trained policies from Python: :func:`train`, :func:`load`, :class:`Policy`.

:func:`train` runs the Rust trainer (``srdqn_run::train``, the same as ``srdqn train``) into a
run folder, with the GIL released; Ctrl-C stops it at the next episode end with a checkpoint
and raises ``KeyboardInterrupt`` (continue with ``train(out=folder, resume=True)``).
:func:`load` reads a run folder's network as a :class:`Policy`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from srdqn import _srdqn as native

ConfigLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def _is_path(config: str) -> bool:
    """A string names a file unless it reads as TOML text (a newline, ``=`` or ``[``)."""
    if os.path.isfile(config):
        return True
    return not any(c in config for c in "\n=[")


def train(
    config: Optional[ConfigLike] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    *,
    sets: Optional[Sequence[str]] = None,
    seed: Optional[int] = None,
    force: bool = False,
    resume: bool = False,
    strict: bool = False,
    total_timesteps: Optional[int] = None,
    episodes: Optional[int] = None,
    env: Any = None,
    rules: Any = None,
    feature_map: Any = None,
    action_map: Any = None,
    action_names: Optional[Sequence[str]] = None,
    eval_env: Any = None,
) -> Path:
    """Trains one run with the Rust trainer into the run folder ``out``; returns the folder.

    Args:
        config: the run's configuration (the format of ``srdqn train --config``; see
            ``crates/run/src/config.rs``): a path to a TOML file (rule paths in it relative to
            its folder), TOML text, or a dict (written as TOML; rule paths relative to the
            current folder). With ``resume=True`` it may be omitted: the folder's own
            ``config.toml`` is used (and a given one ignored). A ``str`` is read as a path
            when it names a file or holds no newline, ``=`` or ``[`` (else as TOML text);
            pass a ``pathlib.Path`` to be explicit.
        out: the run folder; default the config's ``out`` key.
        sets: ``"key=value"`` overrides, as ``srdqn train --set`` (dotted keys, TOML values,
            e.g. ``"agent.learning_rate=1e-3"``).
        seed: the run's seed (overrides the config's ``seed``).
        force: replace a run already in ``out`` (otherwise that is an error).
        resume: continue the checkpointed run in ``out`` exactly where it stopped.
        total_timesteps, episodes: with ``resume=True``, train the run in ``out`` (complete or
            checkpointed) further, to this budget in all. It keeps the schedule of its first
            budget (ε and the replay buffer's cap; ``[budget] schedule_timesteps`` records it),
            so the result is the run of that configuration trained in one go; it continues
            from the run's checkpoint at an episode boundary (``keep_final = "full"``) or
            trains from the start.
        env: the user's own Gymnasium environment (a ``Discrete`` action space; observations
            as :mod:`srdqn.external` reads them): the run's ``[env]`` becomes
            ``name = "external"`` with the environment's id, and the Rust learner steps it.
            Pass it again to resume the run. Evaluations run on ``eval_env`` when given,
            else on a ``copy.deepcopy`` of ``env``.
        rules: with ``env``, the partial policy: a rule file or a list of them (the run's
            ``[advisor] policy``; SR-DQN, ``mode = "both"`` unless the config says otherwise);
            ``action_map``: a rule file turning high-level actions into ``do(A)``.
        feature_map: with ``rules``, ``feature_map(obs, info) -> facts`` of a state: atoms as
            ``"key(key_red)"`` or ``("key", "key_red")``; a ``reset()`` method, if it has one,
            is called at every episode start. ``srdqn.minigrid.facts`` is MiniGrid's.
        action_names: with ``env``, the name of each action id in ``do(A)``; default the
            environment's ``unwrapped.actions`` enum (MiniGrid's), else ``a0``, ``a1``, ….
        strict: refuse rules that cannot act as written (a body atom nothing defines,
            ``do(c)`` for no action ``c``, no ``do/1`` at all) with a ``RunError`` before
            anything is written, instead of training with a note in ``run.log`` (such a run
            would be plain DQN).

    Returns:
        The run folder, holding ``config.toml``, ``episodes.csv``, ``evals.csv``,
        ``summary.json``, ``model.bin`` and ``run.log`` (``srdqn_run::folder`` documents them).

    Raises:
        KeyboardInterrupt: Ctrl-C (SIGINT) during training; raised once the run has stopped at
            an episode end and written its checkpoint (the message says how to resume).
        srdqn.ConfigError: a bad configuration (the message names the source, line and key).
        srdqn.RunError: the folder holds a run (without ``force``), is locked by another
            process, has no checkpoint to resume, ...; ``kind`` says which.
        OSError: a file could not be read or written.

    Training runs on a Rust thread with the GIL released; the calling thread runs Python's
    signal handlers every 50 ms, so any exception a handler raises stops the run the same way.
    """
    all_sets: List[str] = [str(s) for s in (sets or [])]
    if seed is not None:
        all_sets.append(f"seed={int(seed)}")
    out_arg = None if out is None else os.fspath(out)
    kwargs: Dict[str, Any] = dict(
        sets=all_sets, force=bool(force), resume=bool(resume), strict=bool(strict)
    )
    if total_timesteps is not None:
        kwargs["total_timesteps"] = int(total_timesteps)
    if episodes is not None:
        kwargs["episodes"] = int(episodes)
    if config is None:
        if not resume and env is None:
            raise TypeError("train() needs a config (a path, TOML text or a dict) or an env")
    elif isinstance(config, Mapping):
        kwargs.update(config_text=native.json_to_toml(json.dumps(config)), name="<config dict>")
    elif isinstance(config, os.PathLike):
        kwargs.update(config_path=os.fspath(config))
    elif isinstance(config, str):
        if _is_path(config):
            kwargs.update(config_path=config)
        else:
            kwargs.update(config_text=config, name="<config string>")
    else:
        raise TypeError(
            f"config: expected a path, TOML text or a dict, not {type(config).__name__}"
        )
    if env is None:
        for name, value in (("rules", rules), ("feature_map", feature_map),
                            ("action_map", action_map), ("action_names", action_names),
                            ("eval_env", eval_env)):
            if value is not None:
                raise TypeError(f"train(): {name} goes with env=, the user's own environment")
        return Path(native.train(out_arg, **kwargs))
    from srdqn.external import World

    if rules is not None and feature_map is None:
        raise TypeError("train(env=..., rules=...) needs feature_map, (obs, info) -> facts")
    world = World(env, feature_map, action_names=action_names, eval_env=eval_env)
    if not resume:
        external = {"name": "external", "id": world.name}
        if config is None:
            kwargs.update(config_text=native.json_to_toml(json.dumps({"env": external})),
                          name="<env>")
        elif isinstance(config, Mapping):
            table = dict(config)
            table["env"] = {**external, **dict(table.get("env", {}))}
            kwargs.update(config_text=native.json_to_toml(json.dumps(table)), name="<config dict>")
        elif "config_text" in kwargs and "[env]" not in kwargs["config_text"]:
            kwargs["config_text"] += "\n[env]\nname = \"external\"\n"
        all_sets.append('env.name="external"')
        all_sets.append(f"env.id={json.dumps(world.name)}")
        if rules is not None:
            paths = [rules] if isinstance(rules, (str, os.PathLike)) else list(rules)
            policy = [os.path.abspath(os.fspath(p)) for p in paths]
            all_sets.append(f"advisor.policy={json.dumps(policy)}")
        if action_map is not None:
            all_sets.append(f"advisor.action_map={json.dumps(os.path.abspath(os.fspath(action_map)))}")
    return Path(native.train(out_arg, world=world, **kwargs))


class Policy:
    """A trained network of a run: greedy actions and Q-values of observations.

    Observations are the environment's own, as the network was trained on them: the flat
    ``uint8`` vector of the run's environment (``obs_shape``, row-major). Accepted forms:

    - DoorKey: the ``image`` of this package's ``DoorKeyEnv`` (``obs_mode="image"``, shape
      ``(7, 7, 3)`` for the partial view, ``(size, size, 3)`` for ``observation="full"``), its
      ``obs_mode="flat"`` vector, or the ``obs_mode="dict"`` observation (its ``image`` is
      used; ``direction`` and ``mission`` are not inputs of the network);
    - OfficeWorld: the ``(114,)`` (or ``(108,)`` with ``observation="position"``) vector of
      ``OfficeWorldEnv``.

    Any array with ``prod(obs_shape)`` entries is taken as one observation; an array of
    ``n * prod(obs_shape)`` entries whose first axis is ``n`` as a batch. Values must be
    integers in ``0..=255`` (float arrays, as some wrappers make, are converted).
    :meth:`make_env` builds the run's environment with matching observations.

    Runs with a reward machine (RM-DQN) take the environment's observation followed by the
    one-hot machine state, and runs with stacked views or the object memory take those:
    :meth:`make_env` builds such environments as training did.
    """

    def __init__(self, run_dir: Union[str, "os.PathLike[str]"], model: str = "final") -> None:
        self._core = native.Policy(os.fspath(run_dir), _model_file(model))
        self.run_dir = Path(run_dir)
        #: The run's configuration as ``config.toml`` records it (TOML text).
        self.config_toml: str = self._core.config_toml
        #: The run's configuration as a dict (the same keys as ``config.toml``).
        self.config: Dict[str, Any] = json.loads(self._core.config_json)
        #: The environment's spaces: ``name``, ``obs_shape``, ``obs_high``, ``action_names``.
        self.spec: Dict[str, Any] = {
            "name": self._core.name,
            "obs_shape": tuple(self._core.obs_shape),
            "obs_high": self._core.obs_high,
            "action_names": list(self._core.action_names),
        }
        self.obs_shape: Tuple[int, ...] = tuple(self._core.obs_shape)
        self.action_names: List[str] = list(self._core.action_names)
        self.n_actions: int = len(self.action_names)
        #: The run's seed; its evaluation episode ``k`` resets with ``eval_seed(seed, k)``.
        self.seed: int = self._core.seed
        self._obs_len = int(np.prod(self.obs_shape))

    def __repr__(self) -> str:
        return f"Policy({str(self.run_dir)!r}, env={self.spec['name']!r}, actions={self.n_actions})"

    def _batch(self, obs: Any) -> Tuple[np.ndarray, bool]:
        if isinstance(obs, Mapping):
            if "image" not in obs:
                raise ValueError("a dict observation needs an 'image' entry")
            obs = obs["image"]
        arr = np.asarray(obs)
        if arr.dtype != np.uint8:
            if arr.dtype.kind not in "biuf":
                raise TypeError(f"observation of dtype {arr.dtype}: expected uint8")
            if arr.size and (arr.min() < 0 or arr.max() > 255 or np.any(arr != np.round(arr))):
                raise ValueError("observation entries must be integers in 0..=255")
            arr = arr.astype(np.uint8)
        if arr.size == self._obs_len:
            return np.ascontiguousarray(arr.reshape(1, self._obs_len)), True
        if arr.ndim >= 2 and arr.size == arr.shape[0] * self._obs_len:
            return np.ascontiguousarray(arr.reshape(arr.shape[0], self._obs_len)), False
        raise ValueError(
            f"observation of shape {arr.shape}: the network takes {self._obs_len} entries "
            f"(shape {self.obs_shape}), or a batch (n, ...) of them"
        )

    def q_values(self, obs: Any) -> np.ndarray:
        """Q-values: ``(n_actions,)`` float32 for one observation, ``(n, n_actions)`` for a
        batch."""
        batch, single = self._batch(obs)
        q = self._core.q_values_batch(batch)
        return q[0] if single else q

    def act(self, obs: Any) -> Union[int, np.ndarray]:
        """The greedy action (``int``; the first of equal maxima, as ``np.argmax``), or an
        ``int64`` array of them for a batch."""
        q = self.q_values(obs)
        if q.ndim == 1:
            return int(np.argmax(q))
        return np.argmax(q, axis=1)

    def weights(self, layout: str = "torch") -> Dict[str, np.ndarray]:
        """The network's tensors as the ``state_dict`` of its PyTorch equivalent: a dict of
        ``float32`` arrays, in module order, with the names and shapes of
        :meth:`export`'s file (``srdqn export``).

        ``layout="torch"``: an ``nn.Sequential`` (``0.weight``, ``0.bias``, ``2.weight``, ...;
        ``nn.Linear`` weights ``[out, in]``, a ``nn.ReLU`` at every odd index); ``"sb3"``:
        Stable-Baselines3's ``DQNPolicy`` (``q_net.q_net.0.weight``, ..., and the same values
        as ``q_net_target.q_net.*``), for ``MlpPolicy`` runs only. :meth:`architecture` lists
        the modules and says how an observation becomes the first one's input.

        Raises:
            ValueError: an unknown layout, or one that cannot hold this network exactly (the
                message says why: SB3's CnnPolicy is another CNN, ...).
        """
        return dict(self._core.weights(str(layout)))

    def architecture(self, layout: str = "torch") -> Dict[str, Any]:
        """What rebuilds the model of :meth:`weights`: the ``modules`` in order (``class`` and
        constructor arguments), the ``input`` (``encoding`` ``"raw"``, ``"image"`` or
        ``"one_hot"``, its ``obs_scale``, ``shape`` or ``highs`` and the ``rule``), the
        ``action_names`` and ``obs_shape`` (the ``"srdqn"`` metadata of the exported file)."""
        return json.loads(self._core.architecture(str(layout)))

    def export(self, path: Union[str, "os.PathLike[str]"], layout: str = "torch") -> Path:
        """Writes the network as a ``.safetensors`` file at ``path`` (atomically) and returns
        the path: the tensors of :meth:`weights` and, as ``__metadata__``, ``format = "pt"``,
        ``srdqn`` (:meth:`architecture` as JSON text) and ``config_toml``. The same file as
        ``srdqn export RUN --out path --layout layout``.

        Raises:
            ValueError: as :meth:`weights`, or ``path`` is a folder.
            OSError: the file cannot be written.
        """
        self._core.export(os.fspath(path), str(layout))
        return Path(path)

    def make_env(self, **kwargs: Any):
        """The run's environment, with the observations this policy takes.

        A run of the plain environment gets this package's Gymnasium class (DoorKey:
        ``obs_mode="flat"`` unless given), ``kwargs`` passed on (``render_mode``, ...). A run
        whose configuration wraps the environment (stacked views, the object memory, a reward
        machine's state) gets :class:`srdqn.envs.RunEnv`, built as training built it (only
        ``render_mode`` is taken then)."""
        from srdqn.envs import DoorKeyEnv, OfficeWorldEnv, RunEnv

        # The recorded config.toml has the wrappers under [agent.extensions] (older ones under
        # [env]).
        env = self.config.get("env", {})
        extensions = self.config.get("agent", {}).get("extensions", {})
        wrapped = (
            int(extensions.get("frame_stack", env.get("frame_stack", 1))) != 1
            or bool(extensions.get("object_memory", env.get("object_memory", False)))
            or "reward_machine" in self.config
            # MiniGrid's family observes the mission's cell beside the view by default, which
            # the package's class (MiniGrid's own observation) does not: the run's own env.
            or env.get("name") == "minigrid"
        )
        if wrapped:
            unknown = set(kwargs) - {"render_mode"}
            if unknown:
                raise TypeError(
                    f"make_env of a run with a wrapped environment takes render_mode only, "
                    f"not {sorted(unknown)}"
                )
            return RunEnv(self.config_toml, **kwargs)
        kind, env_kwargs = self._core.env_kwargs()
        env_kwargs = dict(env_kwargs)
        env_kwargs.update(kwargs)
        if kind == "doorkey":
            env_kwargs.setdefault("obs_mode", "flat")
            return DoorKeyEnv(**env_kwargs)
        return OfficeWorldEnv(**env_kwargs)

    def eval_seeds(self, n: Optional[int] = None) -> List[int]:
        """The reset seeds of the run's greedy evaluation episodes (``n`` default: the run's
        ``n_eval_episodes``)."""
        n = self._core.n_eval_episodes if n is None else int(n)
        return [native.eval_seed(self.seed, k) for k in range(n)]

    def evaluate(
        self, n_episodes: Optional[int] = None, *, first: int = 0, epsilon: float = 0.0
    ) -> List[float]:
        """Returns of the network's episodes on the run's evaluation layouts ``first`` to
        ``first + n_episodes - 1`` (``n_episodes`` default: the run's ``n_eval_episodes``), a
        random action at probability ``epsilon``; played in Rust on the environment the run
        trained on, as the run's own evaluations (``evals.csv``) and ``srdqn eval`` play them.
        With the defaults, the mean is the run's final greedy evaluation."""
        n = self._core.n_eval_episodes if n_episodes is None else int(n_episodes)
        if n < 0 or first < 0:
            raise ValueError(f"n_episodes {n} and first {first} must be at least 0")
        return [ret for ret, _, _ in self._core.evaluate(n, int(first), float(epsilon))]

    def play(self, n_episodes: Optional[int] = None) -> List[float]:
        """Returns of greedy episodes on the run's evaluation seeds, stepped from Python
        through :meth:`make_env` and :meth:`act`: the same returns as :meth:`evaluate`."""
        env = self.make_env()
        returns = []
        for s in self.eval_seeds(n_episodes):
            obs, _ = env.reset(seed=s)
            total, done = 0.0, False
            while not done:
                obs, reward, terminated, truncated, _ = env.step(self.act(obs))
                total += float(reward)
                done = terminated or truncated
            returns.append(total)
        return returns


def _model_file(model: str) -> Optional[str]:
    if model == "final":
        return None
    if model == "best":
        return "best_model.bin"
    return os.fspath(model)


def load(run_dir: Union[str, "os.PathLike[str]"], model: str = "final") -> Policy:
    """The trained network of the run folder ``run_dir`` as a :class:`Policy`: ``model`` is
    ``"final"`` (``model.bin``; or, for a ``checkpoint/`` folder inside a run folder, its
    ``online.bin``), ``"best"`` (``best_model.bin``, the network of the run's best greedy
    evaluation, as SB3's ``EvalCallback`` keeps it), or a file of the run folder
    (``"snapshots/model_N_steps.bin"``)."""
    return Policy(run_dir, model)


def eval_seed(seed: int, k: int) -> int:
    """The reset seed of evaluation episode ``k`` of a run with seed ``seed``."""
    return native.eval_seed(seed, k)
