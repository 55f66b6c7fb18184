"""Perception-based linear fuzzy Q-learning with TD(λ): the value of a candidate from its percepts.

Source: Berenji & Vengerov (coordination of fuzzy RL agents in the tileworld, 2002; co-evolutionary
perception-based RL for sensor allocation, Berenji, Vengerov & Ametha); the fuzzy RL tutorial
(seed ``001``); ``spec/algorithms.md`` §4c.

A *perception rulebase* maps the perceived features of one candidate choice (a neighbouring cell
of the tileworld, a target a sensor could align with) to its value: rule ``i`` reads "IF x1 is A_i
and x2 is B_i THEN Q is θ_i", so that, with ``w_i(s, a)`` the normalised applicability (rule
strength) of rule ``i`` on the features of candidate ``a`` in state ``s``::

    Q(s, a, θ) = Σ_i θ_i w_i(s, a),          ∇_θ Q = (w_1, …, w_M)
    δ_t = r_t + γ max_a Q(s_{t+1}, a) − Q(s_t, a_t)          (0 for the max at a terminal)
    e_t = γλ e_{t−1} + w(s_t, a_t),          θ ← θ + α δ_t e_t

i.e. ``θ_i ← θ_i + α δ_t Σ_{τ≤t} (γλ)^{t−τ} w_i(s_τ, a_τ)``. The candidates of a state are scored
together: their feature rows go through the inference engine in *one* batched call.

The rulebase is a TSK one: its single output's terms are ``constant`` consequents, and θ are their
values — learned in place in the compiled engine's parameter vector, so that
:meth:`PerceptionQ.rulebase` is the learned rulebase and ``fis(X)`` (weighted-average
defuzzification) gives the same Q. Rules may share a consequent term; its θ then has as feature
the sum of their normalised strengths. A candidate on which no rule fires has all-zero features
(Q = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fuzzyrl.agents.exploration import ExplorationConfig, greedy
from fuzzyrl.agents.population import MemberDraws, select
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray

__all__ = ["PRLConfig", "PerceptionQ", "PerceptionQPopulation"]


@dataclass
class PRLConfig(ExplorationConfig):
    """Hyper-parameters of perception-based TD(λ) (ours unless the experiment fixes them)."""

    #: discount factor γ.
    gamma: float = 0.9
    #: learning rate α.
    learning_rate: float = 0.1
    #: trace decay λ (the sensor-allocation study compares 0, 0.5 and 0.9).
    trace_decay: float = 0.0


class PerceptionQ:
    """Linear fuzzy Q over perceived candidate features, learned by TD(λ).

    Parameters
    ----------
    rulebase
        The perception rulebase (inputs: the features of one candidate; one output whose terms
        are ``constant`` consequents: the θ).
    config
        :class:`PRLConfig`.
    rng
        The random source of exploration (e.g. the owning agent's ``rng``).
    """

    def __init__(self, rulebase: RuleBase, config: PRLConfig, rng: np.random.Generator):
        if len(rulebase.outputs) != 1:
            raise ValueError("a perception rulebase has one output (the value Q)")
        out = rulebase.outputs[0]
        bad = [t.name for t in out.terms if t.shape != "constant"]
        if bad:
            raise ValueError(
                f"the consequents of a perception rulebase are constants (θ); "
                f"'{out.name}' has {', '.join(bad)} of other shapes"
            )
        self.config = config
        self.rng = rng
        self.fis = CompiledFIS(rulebase)
        self.explorer = config.explorer()
        self._theta_index = np.array(
            [self.fis.param_index(out.name, t.name).start for t in out.terms], dtype=np.intp
        )
        # rule → consequent term (one-hot), so that features are per θ
        terms = out.term_names
        self._rule_term = np.zeros((self.fis.n_rules, len(terms)))
        for r, rule in enumerate(rulebase.rules):
            self._rule_term[r, terms.index(rule.consequents[0].term)] = 1.0
        self.e = np.zeros(len(terms))

    @property
    def theta(self) -> Array:
        """The current θ (a copy; they live in ``fis.params``)."""
        return self.fis.params[self._theta_index].copy()

    def features(self, X: Array) -> Array:
        """``w(s, a)`` per θ for candidate feature rows ``X[n, n_inputs]`` → ``[n, M]``."""
        w = self.fis.strengths(np.atleast_2d(np.asarray(X, dtype=float)))
        total = w.sum(axis=1, keepdims=True)
        w_hat = np.divide(w, total, out=np.zeros_like(w), where=total > 0.0)
        return w_hat @ self._rule_term

    def values(self, features: Array) -> Array:
        """``Q = features · θ`` for feature rows ``[n, M]``."""
        return features @ self.fis.params[self._theta_index]

    def choose(self, X: Array, explore: bool = True) -> tuple[int, Array]:
        """Score the candidates ``X[n, n_inputs]``; return the chosen index and all features.

        ``explore=False`` takes the best candidate (random tie-break).
        """
        F = self.features(X)
        q = self.values(F)
        k = self.explorer.select(q, self.rng) if explore else greedy(q, self.rng)
        return int(k), F

    def start_episode(self) -> None:
        """Clear the eligibility trace."""
        self.e[:] = 0.0

    def update(self, chosen: Array, reward: float, next_features: Array | None) -> float:
        """One TD(λ) step for the chosen candidate's features ``w(s_t, a_t)`` ``[M]``.

        ``next_features`` are the features ``[n, M]`` of the next state's candidates (``None`` at
        a terminal). Returns δ.
        """
        c = self.config
        q_next = 0.0 if next_features is None else float(self.values(next_features).max())
        delta = float(reward) + c.gamma * q_next - float(self.values(chosen))
        self.e *= c.gamma * c.trace_decay
        self.e += chosen
        self.fis.params[self._theta_index] += c.learning_rate * delta * self.e
        return delta

    def rulebase(self) -> RuleBase:
        """The perception rulebase with the learned θ."""
        return self.fis.to_rulebase()


class PerceptionQPopulation:
    """``n_agents`` independent :class:`PerceptionQ` learners, evaluated and updated as one batch.

    Member ``i`` is ``PerceptionQ(rulebase, config, rngs[i])``: fed the same candidates and
    rewards, it makes the same choices (from its own generator, drawing what the single learner
    draws) and learns the same θ (to rounding: ~1e-12). The rule strengths do not depend on θ,
    so one ``fis.strengths`` call scores all members' candidates; θ and the traces are stacked
    ``[B, M]``. Every member scores the same number ``n`` of candidates a step.

    Parameters
    ----------
    rulebase, config
        As for :class:`PerceptionQ`; every member gets the same.
    rngs
        One generator a member (``n_agents`` of them).

    Attributes
    ----------
    members : list of PerceptionQ
        The members; their θ are written back by :meth:`sync`.
    theta, e : ndarray [B, M]
        Every member's θ and eligibility trace.
    """

    def __init__(self, rulebase: RuleBase, config: PRLConfig, rngs: list[np.random.Generator]):
        self.members = [PerceptionQ(rulebase, config, rng) for rng in rngs]
        self.config = config
        self.rngs = rngs
        first = self.members[0]
        self.fis = first.fis
        self._rule_term = first._rule_term
        self._theta_index = first._theta_index
        self.theta = np.stack([m.theta for m in self.members])
        self.e = np.zeros_like(self.theta)
        self._one_row = [1] * len(rngs)

    @property
    def n_agents(self) -> int:
        return len(self.members)

    def features(self, X: Array) -> Array:
        """``w(s, a)`` per θ of every member's candidates ``X[B, n, n_inputs]`` → ``[B, n, M]``."""
        X = np.asarray(X, dtype=float)
        B, n = X.shape[:2]
        return self.members[0].features(X.reshape(B * n, -1)).reshape(B, n, -1)

    def values(self, features: Array) -> Array:
        """``Q = features · θ`` of each member's rows ``features[B, ..., M]`` → ``[B, ...]``."""
        return np.einsum("b...m,bm->b...", features, self.theta)

    def choose(self, X: Array, explore: bool = True) -> tuple[Array, Array]:
        """Every member's chosen candidate index ``[B]`` among ``X[B, n, n_inputs]``, and the
        features ``[B, n, M]`` (``explore=False``: the best, random tie-break)."""
        F = self.features(X)
        q = self.values(F)
        if explore:
            levels = np.array([m.explorer.level for m in self.members])
            kind = self.members[0].explorer.kind
            k = select(kind, levels, q, self._one_row, self.rngs)
        else:
            k = greedy(q, MemberDraws(self.rngs, self._one_row))
        return k, F

    def start_episode(self, rows: Array | None = None) -> None:
        """Clear the eligibility traces of the members ``rows`` (all by default)."""
        self.e[slice(None) if rows is None else rows] = 0.0

    def update(self, chosen: Array, rewards: Array, next_features: Array, terminal: Array) -> Array:
        """One TD(λ) step of every member; returns δ ``[B]``.

        ``chosen[B, M]``: the features of each member's chosen candidate; ``next_features[B, n,
        M]``: its next state's candidates, ignored where ``terminal[B]`` (``None`` in
        :meth:`PerceptionQ.update`).
        """
        c = self.config
        q_next = np.where(terminal, 0.0, self.values(next_features).max(axis=1))
        delta = np.asarray(rewards, dtype=float) + c.gamma * q_next - self.values(chosen)
        self.e *= c.gamma * c.trace_decay
        self.e += chosen
        self.theta += (c.learning_rate * delta)[:, None] * self.e
        return delta

    def sync(self) -> None:
        """Write every member's θ and trace back into its :class:`PerceptionQ`."""
        for m, theta, e in zip(self.members, self.theta, self.e, strict=True):
            m.fis.params[m._theta_index] = theta
            m.e[:] = e
