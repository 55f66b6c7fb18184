"""MAC-FRL: coordination of perception-based fuzzy Q-learning agents in the tileworld.

Source: D. Vengerov, H. R. Berenji & A. Vengerov, "Adaptive coordination among fuzzy
reinforcement learning agents performing distributed dynamic load balancing", FUZZ-IEEE 2002
(and its slides "Adaptive Coordination Among Fuzzy Reinforcement Learning Agents" in H. R.
Berenji's tutorial "Fuzzy reinforcement learning", FUZZ-IEEE 2007).

Each agent evaluates the 8 cells ``L_i`` adjacent to its own (the paper's "agents evaluate 8
adjacent locations"; ``allow_stay`` adds its own cell, ours) from their perceived features and
moves to the best one. With the perception rules k ("IF demand potential at L_i is LARGE and
agent potential at L_i is SMALL THEN the Q-value of moving to L_i is q_k") of strengths
``μ_k(L_i)``, normalised over the rules (``w_k = μ_k / Σ_k' μ_k'``, the normalised applicability
of the tutorial's perception-based Q-learning),

* ``Q(s, L_i) = Σ_k w_k(L_i) q_k`` (:class:`fuzzyrl.agents.prl.PerceptionQ`, all agents'
  candidates scored in one engine call);
* fuzzy Q-learning: ``δ_t = r_t + γ max_i Q(s_{t+1}, L_i) − Q(s_t, L_{a_t})`` and
  ``q_k ← q_k + α δ_t e_k`` with the trace ``e ← γλ e + w(s_t, L_{a_t})`` (λ = 0 by default:
  the one-step Q-learning of the paper, ``q_k ← q_k + α δ_t w_k(s_t, a_t)``);
* ε-greedy exploration while training, the greedy move (random tie-break) when testing.

Three kinds of agent (:attr:`MACFRLConfig.kind`):

* ``coordinating`` — rules on the demand and the agent potential (``tileworld_perception.yaml``,
  4 rules);
* ``independent`` — rules on the demand potential only (``tileworld_independent.yaml``, 2 rules);
  they do not perceive the team;
* ``random`` — a uniformly random candidate move every step; nothing is learned.

Multi-agent choice (ours): the agents of a team are homogeneous and share one learner (parameter
sharing, :attr:`MACFRLConfig.parameter_sharing`): one vector ``q`` updated by the TD steps of all
agents in turn (each agent keeps its own trace), so the team learns from 5 transitions a step.
With ``parameter_sharing=False`` every agent learns its own ``q`` from its own transitions.

Protocol of the paper: train for 1 000 steps, then test (greedy, no learning) for 100 steps, in
the same world (``envs.tileworld_v0`` truncates after 1 100 steps); the score is the average
reward per test step (see ``examples/prl_tileworld.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents.base import LearnerConfig
from fuzzyrl.agents.prl import PerceptionQ
from fuzzyrl.agents.prl_team import PerceptionTeam, TeamConfig
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray
Observations = dict[str, Any]

__all__ = ["KINDS", "MACFRLConfig", "MACFRLTeam", "default_rulebase"]

#: the agent kinds of the paper.
KINDS = ("coordinating", "independent", "random")

_RULEBASES = {
    "coordinating": "tileworld_perception",
    "independent": "tileworld_independent",
    "random": "tileworld_perception",
}


@dataclass
class MACFRLConfig(TeamConfig):
    """Hyper-parameters of a MAC-FRL team (the paper publishes none of the learning constants).

    Exploration: ε-greedy with ε = 0.1 while training (ours, :class:`PRLConfig`'s default).
    """

    #: discount γ (ours).
    discount: float = 0.5
    #: learning rate α (ours).
    learning_rate: float = 0.1
    #: trace decay λ (0: the one-step fuzzy Q-learning of the paper).
    trace_decay: float = 0.0
    #: ``"coordinating"``, ``"independent"`` or ``"random"`` (the paper's three agents).
    kind: str = "coordinating"
    #: also evaluate staying in place (ours; the paper evaluates the 8 adjacent cells).
    allow_stay: bool = False


def default_rulebase(kind: str) -> RuleBase:
    """The shipped perception rulebase of an agent ``kind``."""
    if kind not in KINDS:
        raise ValueError(f"unknown tileworld agent kind '{kind}': one of {', '.join(KINDS)}")
    return load_rulebase(rulebase_path(_RULEBASES[kind]))


class MACFRLTeam(PerceptionTeam):
    """The agents of one tileworld team: one decision, ``"move"``, whose candidates are the cells
    the moves lead to.

    The perception rulebase's input names are keys of the observation (per-move arrays of
    ``envs.tileworld_v0``: ``demand_potential``, ``agent_potential``); by default it is the
    shipped rulebase of ``config.kind``. Parameters as :class:`PerceptionTeam`'s (``rulebases``:
    ``{"move": ...}``).
    """

    name: ClassVar[str] = "mac_frl"
    config_class: ClassVar[type[LearnerConfig]] = MACFRLConfig
    experiment_policy: ClassVar[str] = "move"
    config: MACFRLConfig

    def _setup(self) -> None:
        if self.config.kind not in KINDS:
            raise ValueError(f"unknown kind '{self.config.kind}': one of {', '.join(KINDS)}")
        super()._setup()
        self.percept_names = self.policy.fis.rulebase.input_names
        self.moves = np.arange(0 if self.config.allow_stay else 1, 9)

    def default_rulebases(self) -> dict[str, RuleBase]:
        return {"move": default_rulebase(self.config.kind)}

    @property
    def policy(self) -> PerceptionQ:
        """The team's one decision."""
        return self.policies["move"]

    @property
    def learns(self) -> bool:
        """False for random agents."""
        return self.config.kind != "random"

    def percepts(self, observations: Observations, policy: str = "move") -> Array:
        """The rulebase's inputs at every candidate move of every agent, ``[N, C, n_inputs]``."""
        return np.stack(
            [
                np.stack([observations[a][name][self.moves] for name in self.percept_names], -1)
                for a in self.agents
            ]
        )

    def chosen(self, actions: dict[str, int], policy: str = "move") -> Array:
        """The candidate index of every agent's move."""
        return np.searchsorted(self.moves, [int(actions[a]) for a in self.agents])

    def to_actions(self, choices: dict[str, Array]) -> dict[str, int]:
        """The moves of the chosen candidates."""
        return {a: int(self.moves[c]) for a, c in zip(self.agents, choices["move"], strict=True)}

    def _choose(self, observations: Observations, explore: bool) -> dict[str, int]:
        if not self.learns:
            return self.to_actions(
                {"move": self.rng.integers(len(self.moves), size=len(self.agents))}
            )
        return super()._choose(observations, explore)

    def observe(
        self,
        observations: Observations,
        actions: dict[str, int],
        rewards: dict[str, float],
        next_observations: Observations,
        terminations: dict[str, bool],
        truncations: dict[str, bool],
        infos: dict[str, Any],
    ) -> None:
        """One fuzzy Q-learning step of every agent (in turn, on the shared q when shared)."""
        if self.learns:
            super().observe(
                observations, actions, rewards, next_observations, terminations, truncations, infos
            )
