"""SR-DQN as a Stable-Baselines3 algorithm: :class:`SRDQN`, a ``DQN`` whose exploration and
exploitation are steered by ASP rules reasoned over by this package's :class:`~srdqn.Reasoner`.

It is SB3's ``DQN`` with three changes, the paper's (Veronese, Farinelli, Meli, AAMAS 2026):

- **exploration**: with probability ε, an action drawn with weight ρ for each action the rules
  entail (``do(A)``) and 1 − ρ for the others (uniform when they entail none);
- **exploitation**: the argmax of Q(s, a)·(1 + ε·w_a), w_a = ρ or 1 − ρ as above;
- **ε per episode** (``per_episode_epsilon=True``, the paper's Algorithm 1): SB3's linear
  schedule, read only when an episode ends, so ε is constant within an episode.

A_π, the weights and the rescaling are the Rust learner's own (:class:`srdqn.Advisor`, memoised
by the state's facts). Everything else is SB3's: the replay buffer, the target network, callbacks, logging,
``save``/``load`` and vector environments. ``predict(obs, deterministic=True)`` is the network
alone (greedy), as SB3's; the rules act only while learning.

The rules see the state through ``feature_map(obs, info)``: a callable returning ground atoms,
each a ``str`` (``"key(key_red)"``) or a tuple (``("key", "key_red")``). With several
environments, each gets its own copy (``copy.deepcopy``); a feature map with a ``reset()``
method has it called when its environment's episode starts (episode memory).

Needs ``stable-baselines3`` (and so PyTorch); importing this module without them raises
``ImportError`` saying so.
"""

from __future__ import annotations

import copy
import os
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

try:
    import torch as th
    from stable_baselines3 import DQN
    from stable_baselines3.common.vec_env import VecEnv
except ImportError as e:  # pragma: no cover - exercised only without SB3
    raise ImportError(
        "srdqn.sb3 needs stable-baselines3 and torch: pip install stable-baselines3"
    ) from e

from srdqn._srdqn import Advisor

Fact = Union[str, Tuple[Union[str, int], ...]]
FeatureMap = Callable[[Any, Dict[str, Any]], Iterable[Fact]]

def _read_rules(rules: Union[str, "os.PathLike[str]", Sequence[Union[str, "os.PathLike[str]"]]]):
    """(name, text) of each rule file."""
    paths = [rules] if isinstance(rules, (str, os.PathLike)) else list(rules)
    out = []
    for p in paths:
        with open(p, encoding="utf-8") as f:
            out.append((os.fspath(p), f.read()))
    return out


class SRDQN(DQN):
    """SB3's ``DQN`` steered by ASP rules (see the module documentation).

    Args:
        policy, env: as ``DQN``'s (a ``Discrete`` action space).
        rules: the partial policy: a path or a list of paths of ASP files.
        feature_map: ``feature_map(obs, info) -> facts`` of one environment's observation.
        action_map: ASP files that turn high-level actions into ``do(A)`` (optional).
        action_names: the name of each action id in the rules' ``do(A)``; default: the
            environment's ``unwrapped.actions`` enum when it has one (MiniGrid: ``left``,
            ``right``, ``forward``, ``pickup``, ``drop``, ``toggle``, ``done``), else
            ``a0``, ``a1``, ….
        rho: ρ, the weight of the suggested actions (the paper's 0.8).
        mode: ``"both"`` (exploration and exploitation, SR-DQN), ``"exploration"`` or
            ``"exploitation"``.
        per_episode_epsilon: ε changes only at episode ends (the paper's); ``False`` is SB3's
            per-step schedule.
        exploration_fraction, exploration_final_eps: the paper's ε_r = ε_f = 0.3 by default
            (SB3's own defaults are 0.1 and 0.05).
        **kwargs: any other ``DQN`` argument, with SB3's defaults.
    """

    def __init__(
        self,
        policy: Any,
        env: Any,
        *,
        rules: Any = None,
        feature_map: Optional[FeatureMap] = None,
        action_map: Any = None,
        action_names: Optional[Sequence[str]] = None,
        rho: float = 0.8,
        mode: str = "both",
        per_episode_epsilon: bool = True,
        exploration_fraction: float = 0.3,
        exploration_final_eps: float = 0.3,
        **kwargs: Any,
    ) -> None:
        if mode not in ("both", "exploration", "exploitation"):
            raise ValueError(f"mode {mode!r}: expected 'both', 'exploration' or 'exploitation'")
        if not 0.0 <= rho <= 1.0:
            raise ValueError(f"rho {rho}: expected a value in [0, 1]")
        super().__init__(
            policy,
            env,
            exploration_fraction=exploration_fraction,
            exploration_final_eps=exploration_final_eps,
            **kwargs,
        )
        self.rho = float(rho)
        self.mode = mode
        self.per_episode_epsilon = bool(per_episode_epsilon)
        self._episode_epsilon = self.exploration_initial_eps
        self.advised_steps = 0
        self.advisor: Optional[Advisor] = None
        self._feature_maps: List[Any] = []
        self._infos: List[Dict[str, Any]] = []
        # SB3's load makes the object without an environment and fills it from the file:
        # the rules come back from the saved sources (``rules_sources``), the feature map is given
        # to ``load`` again.
        if rules is not None:
            sources = _read_rules(rules) + (_read_rules(action_map) if action_map else [])
            #: The rule files' (name, text), saved with the model.
            self.rules_sources = sources
            n_actions = int(self.action_space.n)
            names = list(action_names) if action_names else self._action_names(n_actions)
            if len(names) != n_actions:
                raise ValueError(f"action_names: {len(names)} names for {n_actions} actions")
            self.action_names = names
            self._attach(feature_map)

    def _attach(self, feature_map: Optional[FeatureMap]) -> None:
        """The advisor from the saved rules, and one copy of ``feature_map`` per environment."""
        if feature_map is None:
            raise TypeError("SRDQN needs feature_map, the callable (obs, info) -> facts")
        self.advisor = Advisor(self.rules_sources, self.action_names, self.rho, self.mode)
        self._feature_maps = [copy.deepcopy(feature_map) for _ in range(self.n_envs)]
        self._infos = [{} for _ in range(self.n_envs)]

    @classmethod
    def load(cls, path, env=None, device="auto", custom_objects=None, print_system_info=False,
             force_reset=True, *, feature_map: Optional[FeatureMap] = None, **kwargs):
        """SB3's ``load``; pass ``feature_map`` (it is not saved) to train further."""
        model = super().load(path, env=env, device=device, custom_objects=custom_objects,
                             print_system_info=print_system_info, force_reset=force_reset,
                             **kwargs)
        if feature_map is not None:
            model._attach(feature_map)
        return model

    def _action_names(self, n_actions: int) -> List[str]:
        env = self.get_env()
        try:
            actions = env.get_attr("actions", [0])[0] if env is not None else None
        except AttributeError:
            actions = None
        if actions is not None:
            try:
                names = [a.name for a in actions]
                if len(names) == n_actions:
                    return names
            except TypeError:
                pass
        return [f"a{i}" for i in range(n_actions)]

    # --- ε: SB3's schedule, read at episode ends -------------------------------------------
    def _on_step(self) -> None:
        super()._on_step()
        if not self.per_episode_epsilon:
            return
        ended = np.asarray(self._last_episode_starts, dtype=bool)
        if ended.any():
            self._episode_epsilon = self.exploration_rate
        self.exploration_rate = self._episode_epsilon
        self.logger.record("rollout/exploration_rate", self.exploration_rate)

    # --- the state each environment is in, for the feature map ------------------------------
    def _setup_learn(self, *args: Any, **kwargs: Any):
        out = super()._setup_learn(*args, **kwargs)
        reset_infos = getattr(self.env, "reset_infos", None) or [{}] * self.n_envs
        for i in range(self.n_envs):
            self._start_episode(i, reset_infos[i])
        return out

    def _start_episode(self, i: int, info: Dict[str, Any]) -> None:
        if i >= len(self._feature_maps):
            return  # loaded without a feature map: predict says so
        if self.advisor is not None:
            self.advisor.reset()
        fm = self._feature_maps[i]
        if hasattr(fm, "reset"):
            fm.reset()
        self._infos[i] = dict(info)

    def _store_transition(self, replay_buffer, buffer_action, new_obs, reward, dones, infos):
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        reset_infos = getattr(self.env, "reset_infos", None)
        for i, done in enumerate(dones):
            if done:
                self._start_episode(i, reset_infos[i] if reset_infos else {})
            elif i < len(self._infos):
                self._infos[i] = infos[i]

    def _facts(self, observation: Any) -> List[List[Fact]]:
        """The facts of each environment's current state, through its feature map."""
        n = self.n_envs
        obs = self._last_original_obs if self._vec_normalize_env is not None else observation
        out = []
        for i in range(n):
            one = {k: v[i] for k, v in obs.items()} if isinstance(obs, dict) else obs[i]
            out.append(list(self._feature_maps[i](one, self._infos[i])))
        return out

    # --- acting -----------------------------------------------------------------------------
    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        """The network alone with ``deterministic=True`` (SB3's); SR-DQN's choice otherwise."""
        if deterministic or not self.policy.is_vectorized_observation(observation):
            return super().predict(observation, state, episode_start, deterministic)
        if self.advisor is None:
            raise RuntimeError("SRDQN.load(..., feature_map=...) is needed to train further")
        states = self._facts(observation)
        n_actions = int(self.action_space.n)
        eps = float(self.exploration_rate)
        with th.no_grad():
            obs_tensor, _ = self.policy.obs_to_tensor(observation)
            q = self.q_net(obs_tensor).cpu().numpy().astype(np.float32)
        actions = np.empty(len(states), dtype=np.int64)
        for i, facts in enumerate(states):
            if np.random.rand() < eps:
                # SR-Exploration: weight ρ on A_π, 1 − ρ elsewhere (uniform when A_π is empty).
                w = self.advisor.exploration_weights(facts)
                if w is None:
                    actions[i] = np.random.randint(n_actions)
                else:
                    w = np.asarray(w, dtype=np.float64)
                    actions[i] = np.random.choice(n_actions, p=w / w.sum())
            else:
                # SR-Exploitation: argmax of Q·(1 + ε·w_a).
                rescaled = self.advisor.rescaled_q(facts, q[i].tolist(), eps)
                actions[i] = int(np.argmax(rescaled))
            self.advised_steps += bool(self.advisor.suggested(facts))
        return actions, state

    def _excluded_save_params(self) -> List[str]:
        # The reasoner is native code and the feature maps may not pickle: rebuilt by the
        # caller (load passes rules and feature_map again through custom_objects).
        return super()._excluded_save_params() + ["advisor", "_feature_maps", "_infos"]
