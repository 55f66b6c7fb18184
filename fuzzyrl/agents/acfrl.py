"""ACFRL: actor-critic fuzzy reinforcement learning for average-cost control.

Berenji & Vengerov (FUZZ-IEEE 2000, where the convergence is proven) and "A convergent
actor-critic-based FRL algorithm with application to power management of wireless transmitters"
(IEEE Trans. Fuzzy Systems 11(4), 2003), as summarised in H. R. Berenji's tutorial "Fuzzy
reinforcement learning", FUZZ-IEEE 2007 (a fuzzy actor, a critic, convergence by the
Tsitsiklis–Konda actor-critic). Marks: **[paper]** what the sources give; **[ours]** every
choice they leave open. Written in costs ``c_t = −r_t`` (the env's reward is the
negative slot cost); the objective is the average cost per step ``J(θ) = lim E[Σ c_t] / T``.

Actor [paper]
    A zero-order TSK rulebase (:attr:`fis`): ``F(x; θ) = Σ_r w_r(x) θ_{k(r)} / Σ_r w_r(x)``
    with ``θ`` the constant consequents (one power level a rule for the power-control actor) and
    ``w_r`` the rule strengths (product inference). ``∂F/∂θ_k = Σ_{r: k(r)=k} ŵ_r``, the
    normalised strengths of the rules concluding ``θ_k``. Where no rule fires, ``F`` is the output
    variable's declared ``default`` and ``∇_θ F = 0`` [engine semantics].

Stochastic policy [paper: Gaussian around the actor's output]
    ``u ~ N(F(x; θ), σ_t²)`` and the env receives ``a = clip(u, low, high)`` (the action box:
    clipping at 0 power). The clipping is treated as part of the env [ours]: the policy is the
    Gaussian over the *unclipped* ``u`` and its score ``∇_θ log π(u|x) = (u − F)/σ² ∇_θ F`` uses
    ``u``, which keeps the likelihood-ratio gradient unbiased whatever the env does with ``u``
    (the censored density of ``a`` at 0 is never needed). Where no rule fires there is nothing
    to learn (``∇_θ F = 0``) and the policy plays the default without noise [ours: exploring an
    empty buffer's power would only cost]. Schedule [ours]:
    ``σ_t = σ_min + (σ_0 − σ_min) / (1 + t/τ_σ)``.

Critic: average-cost TD(λ) [Tsitsiklis & Van Roy, Automatica 35, 1999; Konda & Tsitsiklis]
    A running estimate ρ of the average cost and a differential value ``h(x) = v · φ(x)``::

        δ_t = c_t − ρ_t + h(x_{t+1}) − h(x_t)
        z_t = λ z_{t−1} + φ(x_t)                  (eligibility trace, z = 0 at an episode start)
        v_{t+1} = v_t + α_t δ_t z_t
        ρ_{t+1} = ρ_t + α'_t (c_t − ρ_t),          α'_t = average_learning_rate_scale · α_t

    ``h(x_{t+1})`` is dropped when the env *terminates* (nothing follows); a truncation (time
    limit) bootstraps [Gymnasium's semantics]. ρ moves ``average_learning_rate_scale`` times
    slower than ``v`` [ours: a fast ρ follows the busy periods of the queue and only adds noise
    to δ; the features sum to 1, so ``v`` absorbs a constant error of ρ]. Features [ours]: the
    critic's own fuzzy partition, a product of ``critic_knots`` uniformly spaced triangular labels
    on each rulebase input's range (a partition of unity, so every ``h`` on the knots is
    representable; on the discrete power-control env, with 11 knots on backlog [0, 10] and on
    interference [0.25, 8], every state is a knot: the critic is a table there).

Actor update [paper; sign for costs]
    ``θ_{t+1} = θ_t − β_t δ̃_t (u_t − F(x_t; θ_t)) / σ_t² · M_t⁻¹ ∇_θ F(x_t; θ_t)``: the TD error
    estimates the advantage of ``u_t`` at ``x_t``, so a costlier-than-expected action pushes
    ``F`` away from it. Two positive scalings [ours], both converging, so that asymptotically
    they only rescale β by a fixed positive diagonal matrix (the direction stays one of descent
    and the stationary points are those of J):

    * ``δ̃_t = δ_t / s_t``, ``s_t² ← s_t² + α'_t (δ_t² − s_t²)`` the running mean square of δ:
      one ``actor_learning_rate`` fits costs of any scale (the power-control costs grow tenfold from
      λ = 0.1 to 0.6);
    * ``M_t = diag(max(m_k, activity_floor))``, ``m ← m + α'_t (∇_θ F − m)`` the running mean
      activity of each consequent: a rarely fired rule (a long queue at λ = 0.1) learns at the
      pace of a common one.

    The actor waits ``actor_delay`` steps for the critic (β_t = 0 before) [ours]. ``θ`` is not
    projected [ours]: a consequent may go below 0 (the applied power is clipped), which is how a
    six-rule blend expresses back-off to 0 power.

Learned policy [ours: Polyak–Ruppert averaging, Polyak & Juditsky 1992]
    :meth:`ACFRL.predict` (deterministic) and :meth:`ACFRL.rulebase` use ``θ̄``, the average of
    the actor's iterates weighted towards the recent ones: ``θ̄ ← θ̄ + min(1, c/n) (θ − θ̄)`` at
    the n-th actor step (``c = average_weight``; c = 1 is the plain mean): the deterministic
    policy ``a = clip(F(x; θ̄))``. Exploration and learning use θ.

Step sizes [ours; the form satisfies Konda & Tsitsiklis' conditions]
    ``α_t = α_0 / (1 + t/τ_α)^κ_α`` (critic; ρ, s² and m at ``average_learning_rate_scale``
    times it) and, with ``t' = t − actor_delay``, ``β_t = β_0 / (1 + t'/τ_β)^κ_β`` (actor).

Convergence conditions (what the result relies on; Konda & Tsitsiklis, "On actor-critic
algorithms", SIAM J. Control Optim. 42(4), 2003; Berenji & Vengerov 2000 for the fuzzy actor)
    * two time scales: ``Σ α_t = Σ β_t = ∞``, ``Σ α_t² < ∞``, ``Σ β_t² < ∞`` and
      ``β_t / α_t → 0`` — here ``1/2 < κ_α < κ_β ≤ 1`` (checked by :class:`ACFRLConfig`);
    * for every ``θ`` the Markov chain under the policy is irreducible and aperiodic (the
      power-control queue with Poisson arrivals is), and the policy ``π(u|x; θ)`` is twice
      differentiable in ``θ`` with bounded derivatives — true of the Gaussian around a TSK
      output with fixed labels, for a *fixed* σ;
    * the critic's features are bounded and linearly independent, and the iterates stay
      bounded; the guarantee is convergence of ``θ`` to a neighbourhood of a stationary point of
      ``J`` whose size shrinks with the critic's approximation error (the TD-error actor; λ → 1
      in K–T's TD(λ) critic), not to the global optimum.

    Departures [ours]: σ is annealed towards ``σ_min > 0`` (the limit policy is the Gaussian of
    ``σ_min``, while the deterministic ``clip(F(x; θ̄))`` is evaluated), the iterates are not
    projected onto a bounded set, λ < 1 is fixed, and training is finite: the conditions describe
    the limit only.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any

import numpy as np

from fuzzyrl.agents.base import LearnerConfig, RulebaseLearner
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray

#: most inputs whose actor gradient is memoised (the memo is emptied when full).
_MEMO_SIZE = 65_536


@dataclasses.dataclass
class ACFRLConfig(LearnerConfig):
    """ACFRL's hyper-parameters (all [ours]: the sources publish none of them)."""

    sigma0: float = 1.0  #: initial exploration σ_0, in action units [ours]
    sigma_min: float = 0.25  #: limit exploration σ_min > 0 [ours]
    sigma_steps: float = 20_000.0  #: τ_σ of ``σ_t = σ_min + (σ_0 − σ_min)/(1 + t/τ_σ)`` [ours]
    critic_learning_rate: float = 0.05  #: α_0 of the critic [ours]
    critic_learning_rate_steps: float = 50_000.0  #: τ_α [ours]
    critic_learning_rate_power: float = 0.6  #: κ_α ∈ (1/2, 1) [ours]
    critic_trace_decay: float = 0.5  #: λ of the critic's TD(λ) in [0, 1) [K–T; the value: ours]
    critic_knots: int = 11  #: triangular labels a rulebase input in the critic's partition [ours]
    average_learning_rate_scale: float = 0.01  #: ρ, s² and the activities move at this × α_t [ours]
    actor_learning_rate: float = 1.5e-3  #: β_0, per unit of the normalised TD error δ̃ [ours]
    actor_learning_rate_steps: float = 50_000.0  #: τ_β [ours]
    actor_learning_rate_power: float = 1.0  #: κ_β ∈ (κ_α, 1] so that β_t/α_t → 0 [ours]
    actor_delay: int = 10_000  #: steps of critic-only learning before the actor moves [ours]
    activity_floor: float = 0.05  #: smallest activity m_k in a consequent's step divisor [ours]
    average_weight: float = 10.0  #: c of the iterate average θ̄ (step c/n), ≥ 1 [ours]

    def __post_init__(self) -> None:
        if not 0.0 < self.sigma_min <= self.sigma0:
            raise ValueError(f"need 0 < sigma_min <= sigma0, got {self.sigma_min}, {self.sigma0}")
        if not 0.5 < self.critic_learning_rate_power < self.actor_learning_rate_power <= 1.0:
            raise ValueError(
                "two-timescale step sizes need 1/2 < critic_learning_rate_power < "
                f"actor_learning_rate_power <= 1, got {self.critic_learning_rate_power}, "
                f"{self.actor_learning_rate_power}"
            )
        positive = [
            "critic_learning_rate",
            "critic_learning_rate_steps",
            "actor_learning_rate",
            "actor_learning_rate_steps",
            "sigma_steps",
            "average_learning_rate_scale",
        ]
        bad = [name for name in positive if getattr(self, name) <= 0]
        if bad:
            raise ValueError(f"{', '.join(bad)} must be positive")
        if self.average_weight < 1.0:
            raise ValueError(f"average_weight must be at least 1, got {self.average_weight}")
        if not 0.0 < self.activity_floor <= 1.0:
            raise ValueError(f"activity_floor must be in (0, 1], got {self.activity_floor}")
        if not 0.0 <= self.critic_trace_decay < 1.0:
            raise ValueError(f"critic_trace_decay must be in [0, 1), got {self.critic_trace_decay}")
        if self.critic_knots < 2:
            raise ValueError(f"critic_knots must be at least 2, got {self.critic_knots}")


class TriangleGrid:
    """A product of uniform triangular partitions of a box: sparse features ``φ(x)``.

    Each of the ``d`` inputs has ``n`` triangular labels centred on ``linspace(lo, hi, n)``;
    ``φ(x)`` is the product of one label of each input, so at most ``2^d`` features are non-zero
    and they sum to 1. ``features(x)`` returns their flat indices and values (one state at a
    time, in plain Python: it runs every step).
    """

    def __init__(self, lo: Array, hi: Array, n: int) -> None:
        self.n = int(n)
        self._lo = [float(v) for v in lo]
        self._scale = [(self.n - 1) / float(w) if w > 0 else 0.0 for w in np.subtract(hi, lo)]
        d = len(self._lo)
        self.size = self.n**d
        self._strides = [self.n ** (d - 1 - j) for j in range(d)]
        self._corners = list(itertools.product((0, 1), repeat=d))

    def features(self, x: Array) -> tuple[list[int], list[float]]:
        """Flat indices and values of the ``2^d`` features of ``x`` that may be non-zero."""
        top = self.n - 1
        left: list[int] = []
        frac: list[float] = []
        for xj, lo, scale in zip(x.tolist(), self._lo, self._scale, strict=True):
            pos = min(max((xj - lo) * scale, 0.0), top)
            j = min(int(pos), top - 1)
            left.append(j)
            frac.append(pos - j)
        cells: list[int] = []
        values: list[float] = []
        for corner in self._corners:
            cell, value = 0, 1.0
            for c, j, f, stride in zip(corner, left, frac, self._strides, strict=True):
                cell += (j + c) * stride
                value *= f if c else 1.0 - f
            cells.append(cell)
            values.append(value)
        return cells, values


@dataclasses.dataclass(frozen=True)
class _State:
    """A memoised input vector: whether a rule fires, ``∇_θ F`` and the critic's features."""

    fired: bool
    dF: Array
    cells: list[int]
    values: list[float]


class ACFRL(RulebaseLearner):
    """Actor-critic fuzzy RL: a TSK actor, a Gaussian policy, an average-cost TD critic."""

    name = "acfrl"
    config_class = ACFRLConfig
    config: ACFRLConfig

    def _setup(self) -> None:
        fis = self.fis
        rb = fis.rulebase
        if fis.n_outputs != 1 or rb.operators.defuzzifier != "wavg":
            raise ValueError("the ACFRL actor is a one-output TSK rulebase (defuzzifier: wavg)")
        out = rb.outputs[0]
        if any(t.shape != "constant" for t in out.terms):
            raise ValueError(f"the consequents of '{out.name}' must all be constant terms")
        #: indices in fis.params of the learned consequents, in the output's term order
        self.actor_index = np.array(
            [fis.param_index(out.name, t.name).start for t in out.terms], dtype=np.intp
        )
        term_pos = {t.name: k for k, t in enumerate(out.terms)}
        self._rule_to_param = np.zeros((fis.n_rules, len(out.terms)))
        for r, rule in enumerate(rb.rules):
            for c in rule.consequents:
                self._rule_to_param[r, term_pos[c.term]] = 1.0
        self._lo = float(np.asarray(self.action_space.low).reshape(-1)[0])
        self._hi = float(np.asarray(self.action_space.high).reshape(-1)[0])
        self._dtype = self.action_space.dtype
        self.grid = TriangleGrid(fis.lo, fis.hi, self.config.critic_knots)
        self.critic_weights = np.zeros(self.grid.size)
        self.critic_trace = np.zeros(self.grid.size)
        #: θ̄, the average of the actor's iterates: the policy :meth:`predict` plays
        self.actor_average = fis.params[self.actor_index].copy()
        self.average_cost = 0.0
        self.td_scale = 0.0
        #: running mean of ∂F/∂θ_k, each consequent's share of the actor's activity
        self.activity = np.zeros(len(out.terms))
        self._default = fis.outputs[0].default
        self._memo: dict[bytes, _State] = {}
        self._memo_labels = np.empty(0)
        self._pending: tuple[_State, float, float] | None = None

    # -- the actor, the policy and the schedules --------------------------------------------------
    def _state(self, x: Array) -> _State:
        """What the agent needs of an input vector: ``∇_θ F`` and the critic's features.

        ACFRL learns the consequents only, so ``∇_θ F(x) = ŵ(x) @ D`` (D: rule → consequent) and
        the features do not change during training: both are memoised by input (the memo is
        emptied when the input labels in :attr:`fis` change, and when it holds
        ``_MEMO_SIZE`` inputs).
        """
        fis = self.fis
        labels = fis.params[: fis.n_input_params]
        if len(self._memo) >= _MEMO_SIZE or not np.array_equal(labels, self._memo_labels):
            self._memo.clear()
            self._memo_labels = labels.copy()
        key = x.tobytes()
        state = self._memo.get(key)
        if state is None:
            ev = fis.evaluate(x)
            w = ev.strengths[0]
            fired = bool(ev.fired[0, 0])
            dF = (w / w.sum()) @ self._rule_to_param if fired else np.zeros(len(self.actor_index))
            cells, values = self.grid.features(x)
            state = _State(fired, dF, cells, values)
            self._memo[key] = state
        return state

    def actor(self, x: Array) -> tuple[float, Array]:
        """``F(x; θ)`` and ``∇_θ F`` (over :attr:`actor_index`) at one input vector.

        ``F = ∇_θ F · θ`` (the engine's ``wavg`` of constant consequents), or the output's
        default where no rule fires (there ``∇_θ F = 0``).
        """
        state = self._state(x)
        return self._output(state), state.dF

    def _output(self, state: _State, theta: Array | None = None) -> float:
        """``F`` with consequents ``theta`` (default: the current iterate θ)."""
        if not state.fired:
            return self._default
        return float(state.dF @ (self.fis.params[self.actor_index] if theta is None else theta))

    def sigma(self, t: int | None = None) -> float:
        """The exploration σ_t at step ``t`` (default: the agent's current step)."""
        cfg = self.config
        t = self.num_timesteps if t is None else t
        return cfg.sigma_min + (cfg.sigma0 - cfg.sigma_min) / (1.0 + t / cfg.sigma_steps)

    def step_sizes(self, t: int | None = None) -> tuple[float, float]:
        """``(α_t, β_t)``: the critic's (and ρ's) and the actor's step sizes at step ``t``."""
        cfg = self.config
        t = self.num_timesteps if t is None else t
        alpha = (
            cfg.critic_learning_rate
            / (1.0 + t / cfg.critic_learning_rate_steps) ** cfg.critic_learning_rate_power
        )
        if t < cfg.actor_delay:
            return alpha, 0.0
        s = t - cfg.actor_delay
        beta = (
            cfg.actor_learning_rate
            / (1.0 + s / cfg.actor_learning_rate_steps) ** cfg.actor_learning_rate_power
        )
        return alpha, beta

    def _action(self, u: float) -> Array:
        return np.array([min(max(u, self._lo), self._hi)], dtype=self._dtype)

    # -- the critic -------------------------------------------------------------------------------
    def _value(self, state: _State) -> float:
        w = self.critic_weights
        return sum(w[c] * v for c, v in zip(state.cells, state.values, strict=True))

    def differential_value(self, X: Array) -> Array:
        """The critic's ``h`` at a batch of rulebase inputs ``X[B, n_inputs]``."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        return np.array([self._value(self._state(x)) for x in X])

    # -- hooks ------------------------------------------------------------------------------------
    def act(self, obs: Any) -> Array:
        """Sample ``u ~ N(F, σ_t²)`` (``u = F`` where no rule fires); the env gets ``clip(u)``."""
        state = self._state(self.inputs(obs))
        F = self._output(state)
        u = F + self.sigma() * float(self.rng.standard_normal()) if state.fired else F
        self._pending = (state, F, u)
        return self._action(u)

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
        """One average-cost TD step of the critic and one policy-gradient step of the actor."""
        if self._pending is None:
            raise RuntimeError("observe() called without a preceding act()")
        state, F, u = self._pending
        self._pending = None
        t = self.num_timesteps
        alpha, beta = self.step_sizes(t)
        cost = -float(reward)
        h_next = 0.0 if terminated else self._value(self._state(self.inputs(next_obs)))
        delta = cost - self.average_cost + h_next - self._value(state)
        slow = self.config.average_learning_rate_scale * alpha
        self.average_cost += slow * (cost - self.average_cost)
        self.td_scale += slow * (delta * delta - self.td_scale)
        self.activity += slow * (state.dF - self.activity)
        trace = self.critic_trace
        trace *= self.config.critic_trace_decay
        for c, v in zip(state.cells, state.values, strict=True):
            trace[c] += v
        self.critic_weights += (alpha * delta) * trace
        if beta > 0.0 and self.td_scale > 0.0:
            gain = beta * delta / math.sqrt(self.td_scale) * (u - F) / self.sigma(t) ** 2
            step = state.dF / np.maximum(self.activity, self.config.activity_floor)
            theta = self.fis.params[self.actor_index] - gain * step
            self.fis.params[self.actor_index] = theta
            n = t - self.config.actor_delay + 1
            self.actor_average += min(1.0, self.config.average_weight / n) * (
                theta - self.actor_average
            )

    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self._pending = None
        self.critic_trace[:] = 0.0

    def predict(self, obs: Any, deterministic: bool = True) -> Array:
        """The learned policy ``clip(F(x; θ̄))`` (``deterministic``), or a draw of the current
        Gaussian policy around ``F(x; θ)``."""
        state = self._state(self.inputs(obs))
        if deterministic:
            return self._action(self._output(state, self.actor_average))
        F = self._output(state)
        return self._action(F + self.sigma() * float(self.rng.standard_normal()))

    def rulebase(self) -> RuleBase:
        """The rulebase of the learned policy: the averaged consequents θ̄ written in."""
        params = self.fis.params.copy()
        self.fis.params[self.actor_index] = self.actor_average
        try:
            return self.fis.to_rulebase()
        finally:
            self.fis.params[:] = params

    def episode_metrics(self) -> dict[str, float]:
        return {
            "average_cost": self.average_cost,
            "sigma": self.sigma(),
            "critic_learning_rate": self.step_sizes()[0],
        }

    # -- persistence ------------------------------------------------------------------------------
    def _arrays(self) -> dict[str, Array]:
        out = super()._arrays()
        out["critic_weights"] = self.critic_weights
        out["activity"] = self.activity
        out["critic_trace"] = self.critic_trace
        out["actor_average"] = self.actor_average
        return out

    def _set_arrays(self, arrays: dict[str, Array]) -> None:
        super()._set_arrays(arrays)
        self.critic_weights[...] = arrays["critic_weights"]
        self.activity[...] = arrays["activity"]
        self.critic_trace[...] = arrays["critic_trace"]
        self.actor_average[...] = arrays["actor_average"]

    def _scalars(self) -> dict[str, Any]:
        return {"average_cost": self.average_cost, "td_scale": self.td_scale}

    def _set_scalars(self, scalars: dict[str, Any]) -> None:
        self.average_cost = float(scalars["average_cost"])
        self.td_scale = float(scalars["td_scale"])
