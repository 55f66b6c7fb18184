"""ACFRL: actor-critic fuzzy reinforcement learning for average-cost control.

Berenji & Vengerov (FUZZ-IEEE 2000, where the convergence is proven) and "A convergent
actor-critic-based FRL algorithm with application to power management of wireless transmitters"
(IEEE Trans. Fuzzy Systems 11(4), 2003), as summarised in ``spec/algorithms.md`` §5 and the
fuzzy RL tutorial (seed ``001``: a fuzzy actor, a critic, convergence by the Tsitsiklis–Konda
actor-critic). Marks: **[paper]** what the sources give;
**[ours]** every choice they leave open. Written in costs ``c_t = −r_t`` (the env's reward is the
negative slot cost); the objective is the average cost per step ``J(θ) = lim E[Σ c_t] / T``.

Actor [paper]
    A zero-order TSK rulebase (:attr:`Agent.fis`): ``F(x; θ) = Σ_r w_r(x) θ_{k(r)} / Σ_r w_r(x)``
    with ``θ`` the constant consequents (one power level a rule for the power-control actor) and
    ``w_r`` the rule strengths (product inference). ``∂F/∂θ_k = Σ_{r: k(r)=k} ŵ_r``, the
    normalised strengths of the rules concluding ``θ_k``. Where no rule fires, ``F`` is the output
    variable's declared ``default`` and ``∇_θ F = 0`` [engine semantics].

Stochastic policy [paper: Gaussian around the actor's output]
    ``u ~ N(F(x; θ), σ_t²)`` and the env receives ``a = clip(u, low, high)`` (the action box:
    clipping at 0 power). The clipping is treated as part of the env [ours]: the policy is the
    Gaussian over the *unclipped* ``u`` and its score ``∇_θ log π(u|x) = (u − F)/σ² ∇_θ F`` uses
    ``u``, which keeps the likelihood-ratio gradient unbiased whatever the env does with ``u``
    (the censored density of ``a`` at 0 is never needed). Schedule [ours]:
    ``σ_t = σ_min + (σ_0 − σ_min) / (1 + t/τ_σ)``.

Critic: average-cost TD(0) [Tsitsiklis & Van Roy, Automatica 35, 1999; Konda & Tsitsiklis]
    A running estimate ρ of the average cost and a differential value ``h(x) = v · φ(x)``::

        δ_t = c_t − ρ_t + h(x_{t+1}) − h(x_t)
        ρ_{t+1} = ρ_t + α_t (c_t − ρ_t)
        v_{t+1} = v_t + α_t δ_t φ(x_t)

    ``h(x_{t+1})`` is dropped when the env *terminates* (nothing follows); a truncation (time
    limit) bootstraps [Gymnasium's semantics]. Features [ours]: the critic's own fuzzy partition,
    a product of ``critic_knots`` uniformly spaced triangular labels on each rulebase input's
    range (a partition of unity, so every ``h`` on the knots is representable; on the discrete
    power-control env with 11 knots on backlog [0, 10] and on interference [0.25, 8] the knots
    hold every state, i.e. the critic is exact there).

Actor update [paper, spec §5; sign for costs]
    ``θ_{t+1} = θ_t − β_t δ_t (u_t − F(x_t; θ_t)) / σ_t² ∇_θ F(x_t; θ_t)``: the TD error is an
    estimate of the advantage of ``u_t`` at ``x_t``, so a costlier-than-expected action pushes
    ``F`` away from it. ``θ`` is not projected [ours]; the actor's output can go below 0 (the
    applied power is clipped), which is how a six-rule blend expresses back-off to 0 power.

Step sizes [ours; the form satisfies Konda & Tsitsiklis' conditions]
    ``α_t = α_0 / (1 + t/τ_α)^κ_α`` (critic and ρ), ``β_t = β_0 / (1 + t/τ_β)^κ_β`` (actor).

Convergence conditions (what the result relies on; Konda & Tsitsiklis, "On actor-critic
algorithms", SIAM J. Control Optim. 42(4), 2003; Berenji & Vengerov 2000 for the fuzzy actor)
    * two time scales: ``Σ α_t = Σ β_t = ∞``, ``Σ α_t² < ∞``, ``Σ β_t² < ∞`` and
      ``β_t / α_t → 0`` — here ``1/2 < κ_α < κ_β ≤ 1`` (checked by :class:`ACFRLConfig`);
    * for every ``θ`` the Markov chain under the policy is irreducible and aperiodic (the
      power-control queue with Poisson arrivals and ``σ > 0`` is), and the policy ``π(u|x; θ)`` is
      twice differentiable in ``θ`` with bounded derivatives — true of the Gaussian around a TSK
      output with fixed labels, for a *fixed* σ;
    * the critic's features are bounded and linearly independent; the guarantee is convergence
      of ``θ`` to a neighbourhood of a stationary point of ``J`` whose size shrinks with the
      critic's approximation error (TD-actor variant), not to the global optimum.
    Departures [ours]: σ is annealed towards ``σ_min > 0`` (the limit policy is the Gaussian of
    ``σ_min``; deterministic evaluation uses ``a = clip(F)``), the iterates are not projected
    onto a bounded set, and training is finite, so the conditions describe the limit only.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

import numpy as np

from fuzzyrl.agents.base import Agent, AgentConfig

Array = np.ndarray

#: most inputs whose actor gradient is memoised (the memo is emptied when full).
_MEMO_SIZE = 65_536


@dataclasses.dataclass
class ACFRLConfig(AgentConfig):
    """ACFRL's hyper-parameters (all [ours]: the sources publish none of them)."""

    sigma0: float = 1.0  #: initial exploration σ_0, in action units [ours]
    sigma_min: float = 0.3  #: limit exploration σ_min > 0 [ours]
    sigma_steps: float = 50_000.0  #: τ_σ of ``σ_t = σ_min + (σ_0 − σ_min)/(1 + t/τ_σ)`` [ours]
    critic_lr: float = 0.1  #: α_0 of the critic and of ρ [ours]
    critic_lr_steps: float = 20_000.0  #: τ_α [ours]
    critic_lr_power: float = 0.6  #: κ_α ∈ (1/2, 1] [ours]
    actor_lr: float = 0.002  #: β_0 [ours]
    actor_lr_steps: float = 20_000.0  #: τ_β [ours]
    actor_lr_power: float = 0.9  #: κ_β ∈ (κ_α, 1] so that β_t/α_t → 0 [ours]
    actor_delay: int = 20_000  #: steps of critic-only learning before the actor moves [ours]
    critic_knots: int = 11  #: triangular labels a rulebase input in the critic's partition [ours]

    def __post_init__(self) -> None:
        if not 0.0 < self.sigma_min <= self.sigma0:
            raise ValueError(f"need 0 < sigma_min <= sigma0, got {self.sigma_min}, {self.sigma0}")
        if not 0.5 < self.critic_lr_power < self.actor_lr_power <= 1.0:
            raise ValueError(
                "two-timescale step sizes need 1/2 < critic_lr_power < actor_lr_power <= 1, got "
                f"{self.critic_lr_power}, {self.actor_lr_power}"
            )
        if min(self.critic_lr, self.actor_lr, self.sigma_steps) <= 0:
            raise ValueError("critic_lr, actor_lr and sigma_steps must be positive")
        if min(self.critic_lr_steps, self.actor_lr_steps) <= 0:
            raise ValueError("critic_lr_steps and actor_lr_steps must be positive")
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


class ACFRL(Agent):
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
        self.average_cost = 0.0
        self._default = fis.outputs[0].default
        self._no_rule = np.zeros(len(out.terms))
        self._memo: dict[bytes, Array] = {}
        self._memo_labels = np.empty(0)
        self._pending: tuple[Array, float, float, Array] | None = None
        self._next_features: tuple[Array | None, tuple[list[int], list[float]]] = (None, ([], []))

    # -- the actor, the policy and the schedules --------------------------------------------------
    def actor(self, x: Array) -> tuple[float, Array]:
        """``F(x; θ)`` and ``∇_θ F`` (over :attr:`actor_index`) at one input vector.

        ACFRL learns the consequents only, so ``∇_θ F(x) = ŵ(x) @ D`` (D: rule → consequent) does
        not change during training and is memoised by input (the memo is emptied when the input
        labels in :attr:`Agent.fis` change, and when it holds ``_MEMO_SIZE`` inputs); then
        ``F = ∇_θ F · θ`` — the engine's ``wavg`` — or the output's default where no rule fires.
        """
        fis = self.fis
        labels = fis.params[: fis.n_input_params]
        if not np.array_equal(labels, self._memo_labels) or len(self._memo) >= _MEMO_SIZE:
            self._memo.clear()
            self._memo_labels = labels.copy()
        key = x.tobytes()
        dF = self._memo.get(key)
        if dF is None:
            ev = fis.evaluate(x)
            w = ev.strengths[0]
            dF = (w / w.sum()) @ self._rule_to_param if ev.fired[0, 0] else self._no_rule
            self._memo[key] = dF
        if dF is self._no_rule:
            return self._default, dF
        return float(dF @ fis.params[self.actor_index]), dF

    def sigma(self, t: int | None = None) -> float:
        """The exploration σ_t at step ``t`` (default: the agent's current step)."""
        cfg = self.config
        t = self.num_timesteps if t is None else t
        return cfg.sigma_min + (cfg.sigma0 - cfg.sigma_min) / (1.0 + t / cfg.sigma_steps)

    def step_sizes(self, t: int | None = None) -> tuple[float, float]:
        """``(α_t, β_t)``: the critic's (and ρ's) and the actor's step sizes at step ``t``."""
        cfg = self.config
        t = self.num_timesteps if t is None else t
        alpha = cfg.critic_lr / (1.0 + t / cfg.critic_lr_steps) ** cfg.critic_lr_power
        if t < cfg.actor_delay:
            return alpha, 0.0
        s = t - cfg.actor_delay
        beta = cfg.actor_lr / (1.0 + s / cfg.actor_lr_steps) ** cfg.actor_lr_power
        return alpha, beta

    def _action(self, u: float) -> Array:
        return np.array([min(max(u, self._lo), self._hi)], dtype=self._dtype)

    # -- the critic -------------------------------------------------------------------------------
    def _features(self, x: Array) -> tuple[list[int], list[float]]:
        """The critic's features of ``x`` (those of the last next state are reused)."""
        cached_x, cached = self._next_features
        if cached_x is not None and np.array_equal(cached_x, x):
            return cached
        return self.grid.features(x)

    def differential_value(self, X: Array) -> Array:
        """The critic's ``h`` at a batch of rulebase inputs ``X[B, n_inputs]``."""
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        out = np.empty(len(X))
        for b, x in enumerate(X):
            cells, values = self.grid.features(x)
            out[b] = self.critic_weights[cells] @ values
        return out

    # -- hooks ------------------------------------------------------------------------------------
    def act(self, obs: Any) -> Array:
        """Sample ``u ~ N(F, σ_t²)``; the env gets ``clip(u)``."""
        x = self.inputs(obs)
        F, dF = self.actor(x)
        u = F + self.sigma() * float(self.rng.standard_normal())
        self._pending = (x, F, u, dF)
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
        x, F, u, dF = self._pending
        self._pending = None
        t = self.num_timesteps
        alpha, beta = self.step_sizes(t)
        cost = -float(reward)
        cells, values = self._features(x)
        w = self.critic_weights
        h = w[cells] @ values
        h_next = 0.0
        if not terminated:
            next_x = self.inputs(next_obs)
            next_cells, next_values = self.grid.features(next_x)
            self._next_features = (next_x, (next_cells, next_values))
            h_next = w[next_cells] @ next_values
        delta = cost - self.average_cost + h_next - h
        self.average_cost += alpha * (cost - self.average_cost)
        w[cells] += alpha * delta * np.asarray(values)
        if beta > 0.0:
            self.fis.params[self.actor_index] -= beta * delta * (u - F) / self.sigma(t) ** 2 * dF

    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self._pending = None
        self._next_features = (None, ([], []))

    def predict(self, obs: Any, deterministic: bool = True) -> Array:
        """``clip(F(x))`` (``deterministic``), or a draw of the current Gaussian policy."""
        F, _ = self.actor(self.inputs(obs))
        if not deterministic:
            F += self.sigma() * float(self.rng.standard_normal())
        return self._action(F)

    def episode_metrics(self) -> dict[str, float]:
        return {
            "average_cost": self.average_cost,
            "sigma": self.sigma(),
            "critic_lr": self.step_sizes()[0],
        }

    # -- persistence ------------------------------------------------------------------------------
    def _arrays(self) -> dict[str, Array]:
        out = super()._arrays()
        out["critic_weights"] = self.critic_weights
        return out

    def _set_arrays(self, arrays: dict[str, Array]) -> None:
        super()._set_arrays(arrays)
        self.critic_weights[...] = arrays["critic_weights"]

    def _scalars(self) -> dict[str, Any]:
        return {"average_cost": self.average_cost}

    def _set_scalars(self, scalars: dict[str, Any]) -> None:
        self.average_cost = float(scalars["average_cost"])
