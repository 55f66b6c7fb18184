"""Teams of homogeneous perception-based agents: each decision scored for all agents in one batch.

:class:`TeamPolicy` is one decision (a move, a target, a direction) of every agent of a team;
:class:`PerceptionTeam` is the base of the teams (:mod:`fuzzyrl.agents.tileworld_agents`,
:mod:`fuzzyrl.agents.coevolutionary_prl`): one :class:`TeamPolicy` a decision, the
:class:`~fuzzyrl.train.parallel_loop.Team` protocol, and the common config :class:`TeamConfig`.

The multi-agent side of :class:`fuzzyrl.agents.prl.PerceptionQ` (the learner and its TD(λ)
equations live there): every agent ``i`` of a team has ``C`` candidates (moves, targets,
directions) with perceived features ``X[i, c, :]``; the features ``w`` of all of them come from
one engine call, ``Q = w · θ`` for every candidate, and a learning step applies every agent's
TD(λ) update.

Every agent has its own :class:`~fuzzyrl.agents.prl.PerceptionQ` (its own eligibility trace).
With parameter sharing (:attr:`TeamPolicy.sharing`, ours by default in the team agents) they all
use one compiled rulebase, hence one θ: the agents' TD steps are applied one after the other, in
agent order, to the same θ. Without it every agent learns its own θ. The features do not depend on
θ (only on the input terms, which these learners leave alone), so they are computed once for all
agents either way.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from fuzzyrl.agents.base import LearnerConfig
from fuzzyrl.agents.exploration import greedy
from fuzzyrl.agents.prl import PerceptionQ, PRLConfig
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray
Observations = dict[str, Any]

__all__ = ["PerceptionTeam", "TeamConfig", "TeamPolicy"]


@dataclass
class TeamConfig(PRLConfig, LearnerConfig):
    """What every perception team's config has: TD(λ), exploration, and parameter sharing."""

    #: one θ a decision shared by the agents (ours, the default) or one an agent.
    parameter_sharing: bool = True


class TeamPolicy:
    """The perception-based Q-function of one decision of ``n_agents`` agents.

    Parameters
    ----------
    rulebase
        The perception rulebase (constant consequents θ).
    n_agents
        Agents of the team.
    sharing
        One θ for the team (True) or one an agent.
    config
        TD(λ) constants of the learners (:class:`~fuzzyrl.agents.prl.PRLConfig`).
    rng
        The team's random source.
    """

    def __init__(
        self,
        rulebase: RuleBase,
        n_agents: int,
        sharing: bool,
        config: PRLConfig,
        rng: np.random.Generator,
    ) -> None:
        self.sharing = bool(sharing)
        self.learners = [PerceptionQ(rulebase, config, rng) for _ in range(int(n_agents))]
        if self.sharing:
            for learner in self.learners[1:]:
                learner.fis = self.learners[0].fis  # one parameter vector, hence one θ
        self._cache: tuple[Array, Array] | None = None

    def features(self, X: Array) -> Array:
        """Features ``w`` ``[N, C, M]`` of candidate percepts ``X[N, C, n_inputs]``.

        The last result is kept: the next state's features computed for a learning step are
        those the next action is chosen from.
        """
        X = np.asarray(X, dtype=float)
        if self._cache is not None and np.array_equal(self._cache[0], X):
            return self._cache[1]
        n, c, k = X.shape
        F = self.learners[0].features(X.reshape(n * c, k)).reshape(n, c, -1)
        self._cache = (X, F)
        return F

    def values(self, F: Array) -> Array:
        """``Q`` of every candidate of every agent, ``[N, C]``, from features ``[N, C, M]``."""
        return np.stack([learner.values(f) for learner, f in zip(self.learners, F, strict=True)])

    def start_episode(self) -> None:
        """Clear every agent's eligibility trace."""
        for learner in self.learners:
            learner.start_episode()

    def learn(self, taken: Array, rewards: Array, next_F: Array, terminated: Array) -> None:
        """One TD(λ) step of every agent, in agent order.

        Parameters
        ----------
        taken
            Features of the chosen candidates, ``[N, M]``.
        rewards
            ``[N]``.
        next_F
            Features of the next state's candidates, ``[N, C, M]``.
        terminated
            ``[N]`` bool: no bootstrap from the next state where True.
        """
        for i, learner in enumerate(self.learners):
            learner.update(taken[i], float(rewards[i]), None if terminated[i] else next_F[i])

    @property
    def theta(self) -> Array:
        """θ of every agent's learner, ``[N, M]`` (equal rows when shared)."""
        return np.stack([learner.theta for learner in self.learners])

    def rulebases(self) -> list[RuleBase]:
        """The learned rulebase: one when shared, else one an agent."""
        return [learner.rulebase() for learner in self.learners[: 1 if self.sharing else None]]


class PerceptionTeam(ABC):
    """A team of homogeneous agents, each decision a :class:`TeamPolicy`.

    Implements the :class:`~fuzzyrl.train.parallel_loop.Team` protocol: ``act`` chooses every
    decision of every agent ε-greedily (or by Boltzmann) from its ``Q`` values, ``predict``
    greedily (random tie-break), and ``observe`` makes one TD(λ) step of every decision of every
    agent. A subclass says what the candidates of a decision are (:meth:`percepts`) and how
    choices map to the env's actions (:meth:`to_actions`, :meth:`chosen`).

    Parameters
    ----------
    agents
        The env's ``possible_agents``.
    rulebases
        The perception rulebase of every decision, by name.
    seed
        Seeds the team's generator (exploration and tie-breaks).
    config
        The subclass's :attr:`config_class` (its defaults when None).
    """

    #: registry name (``agent:`` in a multi-agent experiment file, run by
    #: :func:`fuzzyrl.train.parallel_loop.run_parallel_experiment`).
    name: ClassVar[str] = ""
    config_class: ClassVar[type[TeamConfig]] = TeamConfig
    #: a team of a PettingZoo parallel env, not a single Gymnasium agent.
    parallel: ClassVar[bool] = True

    def __init__(
        self,
        agents: list[str],
        rulebases: dict[str, RuleBase],
        seed: int = 0,
        config: TeamConfig | None = None,
    ) -> None:
        self.config = config if config is not None else self.config_class()
        self.agents = list(agents)
        self.rng = np.random.default_rng(seed)
        self.explorer = self.config.explorer()
        self.policies = {
            name: TeamPolicy(
                rb, len(self.agents), self.config.parameter_sharing, self.config, self.rng
            )
            for name, rb in rulebases.items()
        }

    @abstractmethod
    def percepts(self, observations: Observations, policy: str) -> Array:
        """The rulebase inputs of every candidate of ``policy``, ``[N, C, n_inputs]``."""

    @abstractmethod
    def chosen(self, actions: dict[str, Any], policy: str) -> Array:
        """The candidate index of ``policy`` in every agent's action, ``[N]``."""

    @abstractmethod
    def to_actions(self, choices: dict[str, Array]) -> dict[str, Any]:
        """The env's actions from every policy's candidate indices ``[N]``."""

    def learning_rewards(self, rewards: dict[str, float]) -> Array:
        """The reward every agent learns from, ``[N]`` (its own)."""
        return np.array([rewards[a] for a in self.agents], dtype=float)

    def values(self, observations: Observations, policy: str) -> Array:
        """``Q`` of every candidate of ``policy`` for every agent, ``[N, C]``."""
        learner = self.policies[policy]
        return learner.values(learner.features(self.percepts(observations, policy)))

    def _choose(self, observations: Observations, explore: bool) -> dict[str, Any]:
        select = self.explorer.select if explore else greedy
        return self.to_actions(
            {p: select(self.values(observations, p), self.rng) for p in self.policies}
        )

    # -- the Team protocol ------------------------------------------------------------------------
    def on_episode_start(self, observations: Observations) -> None:
        """Clear the eligibility traces."""
        for policy in self.policies.values():
            policy.start_episode()

    def act(self, observations: Observations) -> dict[str, Any]:
        """Every agent's action, each decision chosen ε-greedily (or by Boltzmann)."""
        return self._choose(observations, explore=True)

    def predict(self, observations: Observations) -> dict[str, Any]:
        """Every agent's greedy action (random tie-break)."""
        return self._choose(observations, explore=False)

    def observe(
        self,
        observations: Observations,
        actions: dict[str, Any],
        rewards: dict[str, float],
        next_observations: Observations,
        terminations: dict[str, bool],
        truncations: dict[str, bool],
    ) -> None:
        """One TD(λ) step of every decision of every agent."""
        reward = self.learning_rewards(rewards)
        terminated = np.array([terminations[a] for a in self.agents])
        rows = np.arange(len(self.agents))
        for name, policy in self.policies.items():
            F = policy.features(self.percepts(observations, name))
            next_F = policy.features(self.percepts(next_observations, name))
            policy.learn(F[rows, self.chosen(actions, name)], reward, next_F, terminated)

    def rulebases(self) -> dict[str, list[RuleBase]]:
        """The learned rulebases of every decision (one when shared, else one an agent)."""
        return {name: policy.rulebases() for name, policy in self.policies.items()}
