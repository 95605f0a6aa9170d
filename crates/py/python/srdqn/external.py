"""The user's own Gymnasium environment, as the Rust learner steps it: :class:`World`.

:func:`srdqn.train` with ``env=`` wraps the environment in a :class:`World`; the learner (in
Rust) calls its ``reset`` and ``step``, which return the observation as bytes and the state's
facts, checked against the predicates the rules read.

**Observations** become the bytes the network reads, by this rule:

- a ``Box`` of an integer dtype whose bounds lie in 0..255: its values, row-major;
- ``Discrete(n)`` with n ≤ 256 (start 0): one byte; ``MultiDiscrete`` with every n ≤ 256: one
  byte each;
- a ``Dict``: its subspaces in the Dict's order (Gymnasium's: sorted by key), each as above;
  ``Text`` subspaces and other spaces of ``str`` (MiniGrid's ``mission``) are left out — a feature map still sees them;
- anything else (a float ``Box``, ``Tuple``, ``Graph``) is refused with a ``ValueError``
  naming the subspace.

Each entry's upper bound (``high``, ``n − 1``) scales it to [0, 1] for the network.

**Facts**: ``feature_map(obs, info)`` returns an iterable of atoms, each a ``str``
(``"key(key_red)"``) or a tuple (``("key", "key_red")``), arguments plain constants or ints.
A fact the rules cannot read — unparsable, a predicate they never read, another arity than
theirs — raises :class:`FactError` naming the fact, the episode and step, and the rule that
reads the predicate.
"""

from __future__ import annotations

import copy
import re
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
from gymnasium import spaces

Fact = Any
#: (name, arity, file, line, column) of a predicate the rules read.
ReadPredicate = Tuple[str, int, str, int, int]

_CONSTANT = re.compile(r"^_*[a-z][A-Za-z0-9_']*$")
_INT = re.compile(r"^-?[0-9]+$")


class FactError(ValueError):
    """A fact of the user's feature map that the rules cannot read."""


def _parts(space: spaces.Space, path: Tuple[str, ...] = ()) -> List[Tuple[tuple, str, Any]]:
    """How each subspace becomes bytes: (its keys in the Dicts, kind, upper bounds), kind
    ``box``, ``discrete``, ``multi`` or ``skip``."""
    if isinstance(space, spaces.Dict):
        out: List[Tuple[tuple, str, Any]] = []
        for k, sub in space.spaces.items():
            out += _parts(sub, path + (k,))
        return out
    key = path
    where = "observation_space" + "".join(f"[{k!r}]" for k in path)
    # Text (MiniGrid's MissionSpace is a Space of str too): a feature map reads it, the
    # network does not.
    if isinstance(space, spaces.Text) or getattr(space, "dtype", None) is str:
        return [(key, "skip", None)]
    if isinstance(space, spaces.Box):
        if not np.issubdtype(space.dtype, np.integer):
            raise ValueError(
                f"{where}: a Box of {space.dtype}; the learner reads integer observations "
                "in 0..255 (a float Box is not supported yet)"
            )
        low, high = np.broadcast_to(space.low, space.shape), np.broadcast_to(space.high, space.shape)
        if low.min() < 0 or high.max() > 255:
            raise ValueError(
                f"{where}: bounds {low.min()}..{high.max()}; the learner reads values in 0..255"
            )
        return [(key, "box", high.astype(np.uint8).ravel())]
    if isinstance(space, spaces.Discrete):
        if int(space.start) != 0 or int(space.n) > 256:
            raise ValueError(f"{where}: Discrete({space.n}, start={space.start}); needs start 0, n ≤ 256")
        return [(key, "discrete", np.array([int(space.n) - 1], dtype=np.uint8))]
    if isinstance(space, spaces.MultiDiscrete):
        nvec = np.asarray(space.nvec).ravel()
        if nvec.max() > 256 or np.asarray(getattr(space, "start", 0)).any():
            raise ValueError(f"{where}: MultiDiscrete({space.nvec}); needs every n ≤ 256, start 0")
        return [(key, "multi", (nvec - 1).astype(np.uint8))]
    raise ValueError(f"{where}: a {type(space).__name__} space is not supported")


def _action_names(env: Any, n: int, given: Optional[Sequence[str]]) -> List[str]:
    if given is not None:
        names = [str(a) for a in given]
        if len(names) != n:
            raise ValueError(f"action_names: {len(names)} names for {n} actions")
        return names
    actions = getattr(getattr(env, "unwrapped", env), "actions", None)
    try:
        names = [a.name for a in actions]  # an IntEnum such as MiniGrid's Actions
        if len(names) == n:
            return names
    except TypeError:
        pass
    return [f"a{i}" for i in range(n)]


class World:
    """A Gymnasium environment and its feature map, as the Rust learner steps them."""

    def __init__(
        self,
        env: Any,
        feature_map: Optional[Callable[[Any, Dict[str, Any]], Iterable[Fact]]] = None,
        *,
        action_names: Optional[Sequence[str]] = None,
        eval_env: Any = None,
    ) -> None:
        if not isinstance(env.action_space, spaces.Discrete) or int(env.action_space.start) != 0:
            raise ValueError(f"env.action_space: {env.action_space}; the learner needs Discrete(n)")
        self.env = env
        self.feature_map = feature_map
        self.eval_env = eval_env
        self.parts = _parts(env.observation_space)
        highs = [b for _, kind, b in self.parts if kind != "skip"]
        if not highs:
            raise ValueError("the observation space has nothing the learner can read")
        #: The upper bound of each observation byte.
        self.obs_highs = bytes(np.concatenate(highs).tobytes())
        #: The number of bytes of an observation.
        self.obs_len = len(self.obs_highs)
        self.action_names = _action_names(env, int(env.action_space.n), action_names)
        spec = getattr(env, "spec", None)
        #: The environment's Gymnasium id, or its class's name.
        self.name = spec.id if spec is not None and getattr(spec, "id", None) else type(getattr(env, "unwrapped", env)).__name__
        self.set_inputs(())
        self.episode = -1
        self.steps = 0

    def set_inputs(self, inputs: Sequence[ReadPredicate]) -> None:
        """The predicates the run's rules read (the learner sets them from its rule files)."""
        self.inputs = [tuple(i) for i in inputs]
        self._index = {(n, a): k for k, (n, a, *_) in enumerate(self.inputs)}
        self._arity: Dict[str, Tuple[int, str, int, int]] = {}
        for n, a, f, line, col in self.inputs:
            self._arity.setdefault(n, (a, f, line, col))

    # --- what the learner calls -------------------------------------------------------------
    def reset(self, seed: Optional[int]) -> Tuple[bytes, List[Tuple[int, tuple]]]:
        obs, info = self.env.reset(seed=seed)
        self.episode += 1
        self.steps = 0
        if hasattr(self.feature_map, "reset"):
            self.feature_map.reset()
        return self._bytes(obs), self._facts(obs, info)

    def step(self, action: int) -> Tuple[bytes, float, bool, bool, List[Tuple[int, tuple]]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        return (
            self._bytes(obs),
            float(reward),
            bool(terminated),
            bool(truncated),
            self._facts(obs, info),
        )

    def duplicate(self) -> "World":
        env = self.eval_env if self.eval_env is not None else copy.deepcopy(self.env)
        world = copy.copy(self)
        world.env = env
        world.feature_map = copy.deepcopy(self.feature_map)
        world.episode, world.steps = -1, 0
        return world

    def render(self) -> str:
        try:
            out = self.env.render()
        except Exception:  # a render mode the environment was not made with
            return ""
        return out if isinstance(out, str) else ""

    # --- observation bytes and facts --------------------------------------------------------
    def _bytes(self, obs: Any) -> bytes:
        chunks = []
        for key, kind, _ in self.parts:
            if kind == "skip":
                continue
            value = obs
            for k in key:
                value = value[k]
            chunks.append(np.asarray(value, dtype=np.uint8).ravel())
        out = np.concatenate(chunks) if len(chunks) > 1 else chunks[0]
        if out.size != self.obs_len:
            raise ValueError(f"an observation of {out.size} values; the space has {self.obs_len}")
        return out.tobytes()

    def _where(self) -> str:
        return f"episode {self.episode}, step {self.steps}"

    def _facts(self, obs: Any, info: Dict[str, Any]) -> List[Tuple[int, tuple]]:
        if self.feature_map is None or not self.inputs:
            return []
        out = []
        for fact in self.feature_map(obs, info):
            name, args = self._parse(fact)
            index = self._index.get((name, len(args)))
            if index is None:
                raise FactError(self._unread(fact, name, len(args)))
            out.append((index, args))
        return out

    def _parse(self, fact: Any) -> Tuple[str, tuple]:
        if isinstance(fact, tuple) and fact and isinstance(fact[0], str):
            name, raw = fact[0], list(fact[1:])
        elif isinstance(fact, str):
            text = fact.strip().rstrip(".").strip()
            m = re.fullmatch(r"([^()\s]+)\s*(?:\((.*)\))?", text)
            if not m:
                raise FactError(f"feature map, {self._where()}: fact {fact!r} does not parse as p(a,1)")
            name = m.group(1)
            raw = [a.strip() for a in m.group(2).split(",")] if m.group(2) is not None else []
        else:
            raise FactError(
                f"feature map, {self._where()}: {fact!r} is not a fact (a str such as "
                "\"key(key_red)\" or a tuple such as (\"key\", \"key_red\"))"
            )
        if not _CONSTANT.match(name):
            raise FactError(f"feature map, {self._where()}: fact {fact!r}: {name!r} is not a predicate name")
        args = []
        for a in raw:
            if isinstance(a, (bool, np.bool_)):
                raise FactError(f"feature map, {self._where()}: fact {fact!r}: a bool is not a term")
            if isinstance(a, (int, np.integer)):
                v = int(a)
            elif isinstance(a, str) and _INT.match(a):
                v = int(a)
            elif isinstance(a, str) and _CONSTANT.match(a):
                args.append(a)
                continue
            else:
                raise FactError(
                    f"feature map, {self._where()}: fact {fact!r}: argument {a!r} is neither "
                    "a plain constant (key_red) nor an integer"
                )
            if not -(2**31) <= v < 2**31:
                raise FactError(f"feature map, {self._where()}: fact {fact!r}: {v} does not fit 32 bits")
            args.append(v)
        return name, tuple(args)

    def _unread(self, fact: Any, name: str, arity: int) -> str:
        head = f"feature map, {self._where()}: fact {fact!r}"
        if name in self._arity:
            a, f, line, col = self._arity[name]
            return f"{head}: the rules read {name}/{a}, not {name}/{arity} ({f}:{line}:{col})"
        read = ", ".join(f"{n}/{a}" for n, a, *_ in self.inputs)
        return f"{head}: no rule reads {name}/{arity}; the rules read {read}"
