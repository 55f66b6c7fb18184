"""One perception-based policy of a team of homogeneous agents, scored in one batch.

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

import numpy as np

from fuzzyrl.agents.prl import PerceptionQ, PRLConfig
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray

__all__ = ["TeamPolicy"]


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
