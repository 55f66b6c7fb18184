"""Fuzzy Q-learning (FQL) of Glorennec and Jouffe, with eligibility traces.

Source: L. Jouffe, "Fuzzy inference system learning by reinforcement methods", IEEE Trans. SMC-C
28(3), 1998 (after P. Y. Glorennec, 1994); ``spec/algorithms.md`` §4b.

Each rule ``i`` of the rulebase has ``J`` candidate actions ``a[i, j]`` with values ``q[i, j]``.
With ``ŵ_i(x) = w_i(x) / Σ_r w_r(x)`` the normalised rule strengths (one engine call a step:
the strengths of ``x_{t+1}`` computed for the update are reused to act in ``x_{t+1}``):

* every rule picks a candidate ``k_i`` (ε-greedy or Boltzmann on ``q[i, :]``, each rule
  independently);
* the global action is the strength-weighted sum of the chosen candidates
  ``a(x) = Σ_i ŵ_i a[i, k_i]`` — not the most active rule's candidate;
* ``Q(x, a) = Σ_i ŵ_i q[i, k_i]`` and ``V(x') = Σ_i ŵ_i(x') max_j q[i, j]`` — with the strengths
  of the *next* state ``x'``;
* ``δ = r + γ V(x') − Q(x, a)``, with ``V(x') = 0`` when the episode *terminated* (bootstrapped
  when it was only truncated, Gymnasium's semantics);
* eligibility traces ``e[i, j] ← γλ e[i, j] + ŵ_i(x)`` for ``j = k_i``, ``e[i, j] ← γλ e[i, j]``
  otherwise, reset at the start of each episode; ``q ← q + β δ e``.

Candidates and actions
----------------------
The rulebase has one output variable; its terms are the candidate actions shared by every rule
(``a[i, j]`` = the centre of term ``j``, in file order), so a rule's written consequent only
names where :meth:`FQL.rulebase` starts from. For a one-dimensional
``Box`` action space the weighted sum above is applied, clipped to the space. For a
``Discrete(n)`` action space the output
has ``n`` terms (term ``j`` is action ``j``) and the weighted sum of the chosen candidates' one-hot
vectors is a vote ``Σ_i ŵ_i [k_i = a]``; the action is its argmax (ours: for two actions this is
the weighted sum of ``a ∈ {0, 1}`` rounded, the usual reading of FQL with binary actions).

If no rule fires (``Σ w = 0``, possible only with a rulebase that does not cover its ranges) the
output's default is applied (a uniformly random action for a ``Discrete`` space) and the step
does not change ``q``.

:meth:`FQL.rulebase` returns the learned controller as a rulebase: each rule's consequent is its
greedy candidate (the written one where no candidate is better), which is what
``predict(deterministic=True)`` applies.

Random draws
------------
The rules' choices are made from uniforms (:meth:`Explorer.select_from
<fuzzyrl.agents.exploration.Explorer.select_from>`: two a firing rule for ε-greedy, one for
Boltzmann) taken in order from :attr:`FQL.stream`, a
:class:`~fuzzyrl.agents.exploration.UniformStream` that draws them from the agent's ``rng``
in blocks of ``max(1024, 2 R)``. Why (ours): a population of FQL agents
(:class:`FQLPopulation`) then serves all members' uniforms with one fancy index a step and
still makes every member's choices exactly as its single agent — per-member generator calls
(three a member a step before) were what bounded the population's speed. The stream's block
and position are saved with the agent (``stream`` array, ``stream_pos`` scalar), so a loaded
agent resumes the same draws. (The random action where no rule fires is drawn from ``rng``
directly.)

Practice (our runs, ``examples/fql_cartpole.py``, ``examples/fql_mountaincar.py``)
-----------------------------------------------------------------------------------
* Start optimistic (``q_init`` above any value a candidate can have, e.g. ``1 / (1 − γ)`` for a
  reward of 1 a step): one rule's exploratory choice rarely changes the weighted action, so with
  a pessimistic start each rule tends to keep the first candidate it tried.
* Grid rulebases with an odd number of terms on an input put a term's peak at its middle value;
  near a balance point the rule peaking there outweighs its neighbours and its single choice is
  the action in the whole neighbourhood. An even number of terms avoids that.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from fuzzyrl.agents.base import LearnerConfig, RulebaseLearner
from fuzzyrl.agents.exploration import ExplorationConfig, UniformStream
from fuzzyrl.agents.population import MemberStreams, Population, Transition
from fuzzyrl.fuzzy.model import Consequent, RuleBase
from fuzzyrl.fuzzy.terms import FAMILIES

Array = np.ndarray

__all__ = ["FQL", "FQLConfig", "FQLPopulation"]

#: the least number of uniforms in a block of :attr:`FQL.stream` (ours).
_BLOCK = 1024


@dataclass
class FQLConfig(ExplorationConfig, LearnerConfig):
    """Hyper-parameters of FQL (Jouffe 1998 does not fix them for these tasks: all are ours).

    The exploration fields (:class:`~fuzzyrl.agents.exploration.ExplorationConfig`) apply to
    every rule's choice of candidate.
    """

    #: discount factor γ (ours).
    gamma: float = 0.99
    #: learning rate β (ours).
    learning_rate: float = 0.1
    #: trace decay λ (ours).
    trace_decay: float = 0.9
    #: initial value of every q[i, j] (ours).
    q_init: float = 0.0


class FQL(RulebaseLearner):
    """Jouffe's fuzzy Q-learning (see the module docstring for the equations).

    Attributes
    ----------
    q : ndarray [R, J]
        The values of the candidate actions of every rule.
    candidates : ndarray [J]
        The candidate actions (centres of the output's terms).
    stream : UniformStream
        The uniforms of the rules' choices (module docstring, "Random draws").
    """

    name: ClassVar[str] = "fql"
    config_class: ClassVar[type[LearnerConfig]] = FQLConfig
    config: FQLConfig

    def _setup(self) -> None:
        rb = self.fis.rulebase
        if len(rb.outputs) != 1:
            raise ValueError(
                f"FQL needs a rulebase with one output, '{rb.name}' has {len(rb.outputs)}"
            )
        out = rb.outputs[0]
        self.candidates = np.array(
            [FAMILIES[t.shape].centre(np.array([t.params], dtype=float))[0] for t in out.terms]
        )
        self.discrete = isinstance(self.action_space, spaces.Discrete)
        if self.discrete:
            if self.action_space.n != len(out.terms):
                raise ValueError(
                    f"a Discrete({self.action_space.n}) action space needs {self.action_space.n} "
                    f"terms of '{out.name}', the rulebase has {len(out.terms)}"
                )
        elif not (
            isinstance(self.action_space, spaces.Box) and self.action_space.shape in ((1,), ())
        ):
            raise ValueError("FQL acts on a Discrete or a one-dimensional Box action space")
        self._default = float(out.default) if out.default is not None else float(np.mean(out.range))
        self._written = np.array([out.term_names.index(r.consequents[0].term) for r in rb.rules])
        R, J = self.fis.n_rules, len(out.terms)
        self.q = np.full((R, J), float(self.config.q_init))
        self.e = np.zeros((R, J))
        self.explorer = self.config.explorer()
        self.stream = UniformStream(self.rng, max(_BLOCK, 2 * R))
        self._cache: tuple[Array, Array, Array] | None = None  # (x, firing rules, ŵ)
        self._step: tuple[Array, Array, Array, float] | None = None  # (rules, ŵ, k, Q) of act

    # -- fuzzy side ------------------------------------------------------------------------------
    def firing(self, obs: Any) -> tuple[Array, Array]:
        """The rules that fire in ``x`` and their ŵ (both empty if none fires).

        The rules with ŵ = 0 play no part in a step (they add nothing to the action, to Q, V or
        the traces), so only the firing ones choose candidates. The last next state's result is
        reused when the loop acts in it.
        """
        x = self.inputs(obs)
        c = self._cache
        if c is not None and (c[0] == x).all():
            return c[1], c[2]
        w = self.fis.strengths(x)
        idx = np.flatnonzero(w)
        phi = w[idx] / w[idx].sum()
        self._cache = (x, idx, phi)
        return idx, phi

    def _action(self, idx: Array, phi: Array, k: Array) -> Any:
        """The global action of the firing rules ``idx`` choosing candidates ``k``."""
        if not len(idx):
            if self.discrete:
                return int(self.action_space.start + self.rng.integers(self.action_space.n))
            return np.full(self.action_space.shape, self._default, dtype=self.action_space.dtype)
        if self.discrete:
            votes = np.bincount(k, weights=phi, minlength=len(self.candidates))
            return int(self.action_space.start + np.argmax(votes))
        a = np.clip(phi @ self.candidates[k], self.action_space.low, self.action_space.high)
        return np.asarray(a, dtype=self.action_space.dtype).reshape(self.action_space.shape)

    def _explore(self, q: Array) -> Array:
        """The choices of the rules whose values are ``q[n, J]``, from the stream's uniforms."""
        u = self.stream.take(len(q) * self.explorer.draws).reshape(len(q), self.explorer.draws)
        return self.explorer.select_from(q, u)

    def state_value(self, idx: Array, phi: Array) -> float:
        """``V(x) = Σ_i ŵ_i(x) max_j q[i, j]`` over the firing rules ``idx``."""
        return float(phi @ self.q[idx].max(axis=1))

    # -- hooks -----------------------------------------------------------------------------------
    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self.e[:] = 0.0

    def act(self, obs: Any) -> Any:
        idx, phi = self.firing(obs)
        k = self._explore(self.q[idx])
        q_sa = float(phi @ self.q[idx, k])
        self._step = (idx, phi, k, q_sa)
        return self._action(idx, phi, k)

    def observe(
        self,
        obs: Any,
        action: Any,
        reward: float,
        next_obs: Any,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        idx, phi, k, q_sa = self._step
        idx_next, phi_next = self.firing(next_obs)
        if not len(idx):
            return
        v_next = 0.0 if terminated else self.state_value(idx_next, phi_next)
        delta = float(reward) + self.config.gamma * v_next - q_sa
        self.e *= self.config.gamma * self.config.trace_decay
        self.e[idx, k] += phi
        self.q += self.config.learning_rate * delta * self.e

    def on_episode_end(self, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
        self.explorer.end_episode()

    def predict(self, obs: Any, deterministic: bool = True) -> Any:
        idx, phi = self.firing(obs)
        q = self.q[idx]
        k = np.argmax(q, axis=1) if deterministic else self._explore(q)
        return self._action(idx, phi, k)

    # -- results and persistence -----------------------------------------------------------------
    def greedy_choices(self) -> Array:
        """Each rule's greedy candidate; the written consequent where no candidate beats it."""
        rows = np.arange(len(self._written))
        best = np.argmax(self.q, axis=1)
        keep = self.q[rows, self._written] >= self.q[rows, best]
        return np.where(keep, self._written, best)

    def rulebase(self) -> RuleBase:
        """The learned controller: every rule's consequent is its greedy candidate."""
        rb = self.fis.to_rulebase()
        out = rb.outputs[0]
        rules = tuple(
            replace(rule, consequents=(Consequent(out.name, out.terms[j].name),))
            for rule, j in zip(rb.rules, self.greedy_choices(), strict=True)
        )
        return rb.replace(rules=rules)

    def _arrays(self) -> dict[str, Array]:
        return {**super()._arrays(), "q": self.q, "e": self.e, "stream": self.stream.buffer}

    def _set_arrays(self, arrays: dict[str, Array]) -> None:
        super()._set_arrays(arrays)
        self.q[:] = arrays["q"]
        self.e[:] = arrays["e"]
        self.stream.buffer = np.array(arrays["stream"], dtype=float)

    def _scalars(self) -> dict[str, Any]:
        return {"exploration_level": self.explorer.level, "stream_pos": self.stream.pos}

    def _set_scalars(self, scalars: dict[str, Any]) -> None:
        self.explorer.level = float(scalars["exploration_level"])
        self.stream.pos = int(scalars["stream_pos"])


class FQLPopulation(Population[FQL]):
    """``n_agents`` FQL learners trained together (:mod:`fuzzyrl.agents.population`).

    FQL learns only its q tables, so the rulebase is the same for every member: one
    ``fis.strengths`` call a step evaluates all members' states, and the choices, the values,
    the traces and the updates run on the firing rules of all members at once. Each member's
    choices are made from the uniforms of its own stream, as the single agent's
    (:class:`~fuzzyrl.agents.population.MemberStreams`: its blocks stacked, one fancy index a
    step), at its own ε or T.

    Layout: ``q, e [J, B, R]``, candidates first, and a firing rule is ``(member, rule)`` flat
    (``member · R + rule``). Gathering the firing rules' candidates, ``q.reshape(J, -1)[:,
    flat]``, then gives ``[J, N]``, over whose first axis the maxima and the choices
    (:meth:`Explorer.select_from <fuzzyrl.agents.exploration.Explorer.select_from>`) reduce
    fast; the arithmetic is elementwise the single agent's, so the layout changes no number.

    One engine call a step: a transition's update needs the strengths of the next states, and
    where episodes restart the next step needs those of the new start states too. So
    :meth:`observe` only keeps the transition, and its update is made (:meth:`_update`) by
    whichever comes next — :meth:`start`, with one ``fis.strengths`` call on the next states
    and the start states stacked, or :meth:`act`, :meth:`sync` — before anything reads ``q``
    or clears a trace: the same numbers, one call fewer on the steps where episodes end.
    """

    member_class: ClassVar[type[RulebaseLearner]] = FQL
    shared_parameters: ClassVar[bool] = True

    def begin(self) -> None:
        m = self.members[0]
        # [B, R, J] -> a C-contiguous [J, B, R] (its reshape(J, -1) must be a view)
        self.q = np.ascontiguousarray(np.stack([a.q for a in self.batch]).transpose(2, 0, 1))
        self.e = np.ascontiguousarray(np.stack([a.e for a in self.batch]).transpose(2, 0, 1))
        self.candidates = m.candidates
        self.w = np.zeros((len(self.batch), self.fis.n_rules))  # strengths of the current states
        self.streams = MemberStreams([a.stream for a in self.batch])
        self.levels = np.array([a.explorer.level for a in self.batch])  # ε or T a row
        self._step: tuple[Array, Array, Array, Array, Array, Array] | None = None
        self._pending: Transition | None = None  # observed, its update not yet made

    def finish(self) -> None:
        self.sync(np.arange(len(self.batch)))

    def sync(self, rows: Array) -> None:
        self._update()
        for r in rows:
            self.batch[r].q[:] = self.q[:, r].T
            self.batch[r].e[:] = self.e[:, r].T
        self.streams.write_back(rows)

    def keep(self, rows: Array) -> bool:
        self._update()
        # C-contiguous copies (a[:, rows] need not be; e.reshape(-1) must be a view)
        self.q, self.e = (np.ascontiguousarray(a[:, rows]) for a in (self.q, self.e))
        self.w, self.levels = self.w[rows], self.levels[rows]
        self.streams.keep(rows)
        return True

    def _firing(self, w: Array) -> tuple[Array, Array, Array, Array]:
        """Every firing rule, in member order: flat ``member · R + rule``, its member, its ŵ;
        and the number of firing rules of each member (``w`` C-contiguous)."""
        flat = (w != 0.0).ravel().nonzero()[0]  # np.flatnonzero(w), without its wrappers' µs
        owner = flat // w.shape[1]
        strength = w.ravel()[flat]
        total = np.bincount(owner, weights=strength, minlength=len(w))
        return flat, owner, strength / total[owner], np.bincount(owner, minlength=len(w))

    def start(self, rows: Array, X: Array) -> None:
        if self._pending is None:
            self.w[rows] = self.fis.strengths(X)
        else:
            self.w[rows] = self._update(X)
        self.e[:, rows] = 0.0

    def act(self, X: Array) -> Array:
        self._update()
        B, J = len(self.w), len(self.candidates)
        flat, owner, phi, counts = self._firing(self.w)
        m = self.members[0]
        q = self.q.reshape(J, -1)[:, flat]  # [J, N]
        u = self.streams.take(counts, m.explorer.draws)
        k = m.explorer.select_from(q.T, u, self.levels[owner])
        q_k = q.reshape(-1)[k * len(k) + np.arange(len(k))]  # q[k, n] (a flat take: faster)
        q_sa = np.bincount(owner, weights=phi * q_k, minlength=B)
        self._step = (flat, owner, phi, k, q_sa, counts > 0)
        space = self.action_space
        if m.discrete:
            votes = np.bincount(owner * J + k, weights=phi, minlength=B * J).reshape(B, J)
            actions = space.start + votes.argmax(axis=1)
            for i in () if counts.all() else (counts == 0).nonzero()[0]:
                actions[i] = space.start + self.batch[i].rng.integers(space.n)
            return actions
        a = np.bincount(owner, weights=phi * self.candidates[k], minlength=B).astype(float)
        a[counts == 0] = m._default  # (bincount of no rows is an integer array)
        return np.minimum(np.maximum(a[:, None], space.low), space.high).astype(space.dtype)

    def observe(self, t: Transition) -> None:
        self._pending = t

    def _update(self, X_start: Array | None = None) -> Array | None:
        """Make the pending transition's update (if any); the strengths of the states
        ``X_start`` (of the episodes about to start), computed in the same engine call."""
        t, self._pending = self._pending, None
        if t is None:
            return None if X_start is None else self.fis.strengths(X_start)
        flat, owner, phi, k, q_sa, fired = self._step
        cfg = self.config
        B = len(t.X_next)
        both = t.X_next if X_start is None else np.concatenate([t.X_next, X_start])
        w_all = self.fis.strengths(both)
        self.w = w = np.ascontiguousarray(w_all[:B])
        # V(x') = Σ_r w_r max_j q[r, j] / Σ_r w_r, dense over [B, R] (the rules that do not
        # fire add 0): cheaper than gathering the firing rules again
        total = w.sum(axis=1)
        best = np.maximum.reduce(self.q, axis=0)  # max_j q [B, R]
        v_next = (w * best).sum(axis=1) / np.where(total > 0.0, total, 1.0)
        v_next[t.terminated] = 0.0
        delta = t.rewards + cfg.gamma * v_next - q_sa
        rows = slice(None) if fired.all() else fired  # a member on which no rule fired: no step
        self.e[:, rows] *= cfg.gamma * cfg.trace_decay
        self.e.reshape(-1)[k * w.size + flat] += phi  # e[k, member, rule] (unique cells)
        self.q[:, rows] += (cfg.learning_rate * delta[rows])[:, None] * self.e[:, rows]
        return None if X_start is None else w_all[B:]

    def end(self, rows: Array) -> None:
        for r in rows:
            self.batch[r].explorer.end_episode()
            self.levels[r] = self.batch[r].explorer.level
