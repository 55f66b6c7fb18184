"""Perception-based linear fuzzy Q-learning with TD(λ): the value of a candidate from its percepts.

Sources: D. Vengerov, H. R. Berenji & A. Vengerov, "Adaptive coordination among fuzzy
reinforcement learning agents performing distributed dynamic load balancing", FUZZ-IEEE 2002
(the tileworld); H. R. Berenji, D. Vengerov & J. Ametha, "Co-evolutionary perception-based
reinforcement learning for sensor allocation in autonomous vehicles", FUZZ-IEEE 2003; H. R.
Berenji's tutorial "Fuzzy reinforcement learning", FUZZ-IEEE 2007.

A *perception rulebase* maps the perceived features of one candidate choice (a neighbouring cell
of the tileworld, a target a sensor could align with) to its value: rule ``i`` reads "IF x1 is A_i
and x2 is B_i THEN Q is θ_i", so that, with ``w_i(s, a)`` the normalised applicability (rule
strength) of rule ``i`` on the features of candidate ``a`` in state ``s``::

    Q(s, a, θ) = Σ_i θ_i w_i(s, a),          ∇_θ Q = (w_1, …, w_M)
    δ_t = r_t + γ max_a Q(s_{t+1}, a) − Q(s_t, a_t)          (0 for the max at a terminal)
    e_t = γλ e_{t−1} + w(s_t, a_t),          θ ← θ + α δ_t e_t

i.e. ``θ_i ← θ_i + α δ_t Σ_{τ≤t} (γλ)^{t−τ} w_i(s_τ, a_τ)``.

The rulebase is a TSK one: its single output's terms are ``constant`` consequents, and θ are their
values, so that :meth:`PerceptionQ.rulebase` (θ written back) gives the same Q by the engine's
weighted-average defuzzification. Rules may share a consequent term; its θ then has as feature
the sum of their normalised strengths. A candidate on which no rule fires has all-zero features
(Q = 0).

One implementation over a batch axis: a :class:`PerceptionQ` is ``B`` learners, each with its
own eligibility trace, whose candidates are all scored in *one* engine call. A single learner is
``B = 1``; a population of independent learners has one θ and one generator a learner (member
``b`` draws what the single learner of its generator draws, and learns the same θ to rounding);
the agents of a team (:mod:`fuzzyrl.agents.prl_team`) either learn their own θ or share one
(parameter sharing: their TD steps applied to it one after the other, in row order).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fuzzyrl.agents.exploration import ExplorationConfig, greedy
from fuzzyrl.agents.population import MemberDraws
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray

__all__ = ["PRLConfig", "PerceptionQ"]


@dataclass
class PRLConfig(ExplorationConfig):
    """Hyper-parameters of perception-based TD(λ) (ours unless the experiment fixes them)."""

    #: discount γ.
    discount: float = 0.9
    #: learning rate α of θ.
    learning_rate: float = 0.1
    #: trace decay λ (the sensor-allocation study compares 0, 0.5 and 0.9).
    trace_decay: float = 0.0


class PerceptionQ:
    """``B`` linear fuzzy Q-functions over perceived candidate features, learned by TD(λ).

    Every method takes and returns arrays with the learners on the first axis: candidate
    percepts ``X[B, C, n_inputs]``, features ``[B, C, M]``, choices ``[B]``.

    Parameters
    ----------
    rulebase
        The perception rulebase (inputs: the features of one candidate; one output whose terms
        are ``constant`` consequents: the θ, initially their written values).
    config
        :class:`PRLConfig`.
    rng
        The random source of the choices: one generator for the whole batch (a single learner's,
        a team's), or a sequence of one generator a learner.
    n
        The number of learners ``B`` with one generator (default 1); with a sequence of
        generators, their number.
    shared
        One θ for all learners (parameter sharing), else one a learner.

    Attributes
    ----------
    theta : ndarray [P, M]
        The learned θ: one row when shared, else one a learner.
    e : ndarray [B, M]
        Every learner's eligibility trace.
    """

    def __init__(
        self,
        rulebase: RuleBase,
        config: PRLConfig,
        rng: np.random.Generator | Sequence[np.random.Generator],
        n: int = 1,
        shared: bool = False,
    ) -> None:
        if len(rulebase.outputs) != 1:
            raise ValueError("a perception rulebase has one output (the value Q)")
        out = rulebase.outputs[0]
        bad = [t.name for t in out.terms if t.shape != "constant"]
        if bad:
            raise ValueError(
                f"the consequents of a perception rulebase are constants (θ); "
                f"'{out.name}' has {', '.join(bad)} of other shapes"
            )
        if isinstance(rng, np.random.Generator):
            self.draws: np.random.Generator | MemberDraws = rng
        else:
            n = len(rng)
            self.draws = MemberDraws(rng, [1] * n)
        self.n = int(n)
        self.shared = bool(shared)
        self.config = config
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
        self._param_row = np.zeros(self.n, np.intp) if self.shared else np.arange(self.n)
        self.theta = np.tile(self.fis.params[self._theta_index], (1 if shared else self.n, 1))
        self.e = np.zeros((self.n, len(terms)))
        self._cache: tuple[Array, Array] | None = None

    def features(self, X: Array) -> Array:
        """``w(s, a)`` per θ of every learner's candidates ``X[B, C, n_inputs]`` → ``[B, C, M]``.

        The last result is kept: the next states' features computed for a learning step are
        those the next choices are made from.
        """
        X = np.asarray(X, dtype=float)
        if self._cache is not None and np.array_equal(self._cache[0], X):
            return self._cache[1]
        B, C, k = X.shape
        w = self.fis.strengths(X.reshape(B * C, k))
        total = w.sum(axis=1, keepdims=True)
        w_hat = np.divide(w, total, out=np.zeros_like(w), where=total > 0.0)
        F = (w_hat @ self._rule_term).reshape(B, C, -1)
        self._cache = (X.copy(), F)
        return F

    def values(self, features: Array, rows: slice = slice(None)) -> Array:
        """``Q = features · θ`` of the learners ``rows`` (all by default), ``features[n, ...,
        M]`` → ``[n, ...]``."""
        theta = self.theta[self._param_row[rows]]  # [n, M]
        F = features.reshape(len(theta), -1, theta.shape[1])  # [n, ..., M] as [n, C, M]
        # a matrix-vector product a learner (as one learner's F @ θ rounds)
        return (F @ theta[:, :, None]).reshape(features.shape[:-1])

    def choose(self, X: Array, explore: bool = True) -> tuple[Array, Array]:
        """Every learner's chosen candidate ``[B]`` among ``X[B, C, n_inputs]`` (ε-greedy or
        Boltzmann; ``explore=False``: the best, random tie-break), and the features."""
        F = self.features(X)
        select = self.explorer.select if explore else greedy
        return select(self.values(F), self.draws), F

    def start_episode(self) -> None:
        """Clear the eligibility traces."""
        self.e[:] = 0.0

    def update(self, chosen: Array, rewards: Array, next_features: Array, terminal: Array) -> Array:
        """One TD(λ) step of every learner (in row order on a shared θ); returns δ ``[B]``.

        ``chosen[B, M]``: the features of each learner's chosen candidate; ``next_features[B, C,
        M]``: those of its next state's candidates, not bootstrapped from where ``terminal[B]``.
        """
        r = np.asarray(rewards, dtype=float)
        steps = [slice(b, b + 1) for b in range(self.n)] if self.shared else [slice(None)]
        return np.concatenate([self._td(b, chosen, r, next_features, terminal) for b in steps])

    def _td(self, b: slice, chosen: Array, rewards: Array, next_F: Array, terminal: Array) -> Array:
        """The TD(λ) step of the learners ``b`` (whose θ rows are distinct)."""
        c = self.config
        q_next = np.where(terminal[b], 0.0, self.values(next_F[b], b).max(axis=1))
        delta = rewards[b] + c.discount * q_next - self.values(chosen[b], b)
        e = self.e[b]
        e *= c.discount * c.trace_decay
        e += chosen[b]
        self.theta[self._param_row[b]] += (c.learning_rate * delta)[:, None] * e
        return delta

    def rulebase(self, row: int = 0) -> RuleBase:
        """The perception rulebase with the learned θ of row ``row``."""
        self.fis.params[self._theta_index] = self.theta[row]
        return self.fis.to_rulebase()

    def rulebases(self) -> list[RuleBase]:
        """The learned rulebases: one when shared, else one a learner."""
        return [self.rulebase(row) for row in range(len(self.theta))]
