"""Co-evolutionary perception-based RL: sensor allocation and team motion of vehicles.

Source: H. R. Berenji, D. Vengerov & J. Ametha, "Co-evolutionary perception-based reinforcement
learning for sensor allocation in autonomous vehicles", FUZZ-IEEE 2003 (and its slides in H. R.
Berenji's tutorial "Fuzzy reinforcement learning", FUZZ-IEEE 2007).

Every vehicle k learns two policies *separately*, from a *common* reward (co-evolution):

1. individual sensor allocation — which target j to align its camera with, from the perceived
   ``x1 = Σ_n V_n / (1 + d_kn²)`` (targets it expects to track after aligning with j) and
   ``x2 = Σ_m 1 / (1 + d_jm²)`` (other vehicles near j): rules "IF x1 is SMALL/LARGE and x2 is
   SMALL/LARGE THEN θ¹..θ⁴" (``sensor_allocation.yaml``), scored on every candidate target;
2. team motion — which of 9 directions to move in, from the target potential y1 and the vehicle
   potential y2 where the direction leads (``sensor_motion.yaml``), scored on every direction.

Each policy is a perception-based Q-function (:class:`fuzzyrl.agents.prl.PerceptionQ`, scored
for all vehicles at once)
``Q(s, a, θ) = Σ_i θ^i w^i(s, a)`` (normalised rule applicability ``w``) learned by TD(λ)::

    δ_t = r_t + γ max_a Q(s_{t+1}, a, θ) − Q(s_t, a_t, θ)
    θ^i ← θ^i + α δ_t Σ_{τ≤t} (γλ)^{t−τ} w^i(s_τ, a_τ)

with ε-greedy exploration while training and the greedy choice when testing. Both policies are
updated every step from the same reward ``r_t`` — by default the vehicle's own published reward
``r_kj`` (ours; ``team_reward=True``: the team's total). Neither sees the other's choice: each
treats the other as part of its environment, which changes while it learns; the paper's
explanation of its results (performance falls with larger λ, "decreased importance of past
actions due to co-evolution with the second policy") rests on that.

Multi-agent choice (ours): the vehicles are homogeneous and share one θ a policy (parameter
sharing: the vehicles' TD steps applied in turn, one trace a vehicle); ``parameter_sharing=False``
gives every vehicle its own pair of θ.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents.base import LearnerConfig
from fuzzyrl.agents.prl_team import PerceptionTeam, TeamConfig
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray
Observations = dict[str, Any]

__all__ = ["POLICIES", "CoevolutionaryPRLConfig", "CoevolutionaryPRLTeam"]

#: the two policies: name → (shipped rulebase, observation key of the candidates' features).
POLICIES: dict[str, tuple[str, str]] = {
    "sensor": ("sensor_allocation", "x"),
    "motion": ("sensor_motion", "y"),
}


@dataclass
class CoevolutionaryPRLConfig(TeamConfig):
    """Hyper-parameters (the paper publishes λ ∈ {0, 0.5, 0.9} only; the rest are ours).

    Exploration: ε-greedy with ε = 0.1 while training (ours, :class:`PRLConfig`'s default).
    """

    #: discount γ (ours).
    discount: float = 0.9
    #: learning rate α (ours).
    learning_rate: float = 0.05
    #: TD trace decay λ (the paper: 0, 0.5, 0.9).
    trace_decay: float = 0.0
    #: both policies learn from the team's total reward instead of the vehicle's own (ours).
    team_reward: bool = False


class CoevolutionaryPRLTeam(PerceptionTeam):
    """The vehicles of ``envs.sensor_allocation_v0``.

    Two decisions, :data:`POLICIES`: ``"sensor"`` (candidates: the targets) and ``"motion"``
    (candidates: the 9 directions); an action is ``(target, direction)``. The inputs of each
    policy's rulebase are, in order, the columns of the observation's ``x`` (per candidate
    target) or ``y`` (per direction); by default the shipped ``sensor_allocation.yaml`` and
    ``sensor_motion.yaml``. Parameters as :class:`PerceptionTeam`'s (an experiment file's
    ``rulebase:`` is the sensor policy's).
    """

    name: ClassVar[str] = "coevolutionary_prl"
    config_class: ClassVar[type[LearnerConfig]] = CoevolutionaryPRLConfig
    experiment_policy: ClassVar[str] = "sensor"
    config: CoevolutionaryPRLConfig

    def default_rulebases(self) -> dict[str, RuleBase]:
        return {
            policy: load_rulebase(rulebase_path(shipped))
            for policy, (shipped, _) in POLICIES.items()
        }

    def percepts(self, observations: Observations, policy: str) -> Array:
        """The candidates' features of ``policy`` for every vehicle, ``[N, C, 2]``."""
        key = POLICIES[policy][1]
        return np.stack([np.asarray(observations[a][key], dtype=float) for a in self.agents])

    def chosen(self, actions: dict[str, Array], policy: str) -> Array:
        """The target (``"sensor"``) or direction (``"motion"``) every vehicle chose."""
        column = list(POLICIES).index(policy)
        return np.array([int(actions[a][column]) for a in self.agents])

    def to_actions(self, choices: dict[str, Array]) -> dict[str, Array]:
        """``(target, direction)`` of every vehicle."""
        pairs = np.stack([choices[p] for p in POLICIES], axis=1).astype(np.int64)
        return dict(zip(self.agents, pairs, strict=True))

    def learning_rewards(self, rewards: dict[str, float]) -> Array:
        """The common reward of both policies: the vehicle's own, or the team's total."""
        own = super().learning_rewards(rewards)
        return np.full_like(own, own.sum()) if self.config.team_reward else own
