"""MiniGrid's feature map for the ``minigrid`` package's own environments.

``srdqn.minigrid.facts(obs, info)`` gives the facts of a MiniGrid observation (a dict with
``image`` and ``mission``) in the vocabulary of ``docs/minigrid-facts.md``: the same facts as
the Rust map (``MiniGridFeatures``) writes for the same state, so the shipped rules
(``rules/minigrid/``) advise ``gym.make("MiniGrid-KeyCorridorS3R1-v0")`` as they advise
``srdqn/MiniGrid-KeyCorridorS3R1-v0``::

    srdqn.train(config, out, env=gym.make("MiniGrid-KeyCorridorS3R1-v0"),
                rules=["rules/minigrid/keycorridor.lp", "rules/doorkey/action_map.lp"],
                feature_map=srdqn.minigrid.facts)

It keeps the episode's memory (``seen/1``, ``seen_locked/1``, ``unlocked``) and is reset at
each episode start; each environment of a run gets its own copy. One difference, by what
MiniGrid's observation holds: "open the door" (Unlock) names no colour, so ``wanted/1`` of
that mission holds once the locked door has been in view (ours knows it from the start).
"""

from srdqn._srdqn import MiniGridFacts

#: MiniGrid's feature map, ready to pass as ``feature_map``.
facts = MiniGridFacts()

__all__ = ["MiniGridFacts", "facts"]
