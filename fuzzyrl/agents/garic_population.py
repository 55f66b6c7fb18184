"""A population of GARIC agents trained as one batched program (:mod:`fuzzyrl.agents.population`).

Every member tunes its own rulebase parameters, so the members' parameter vectors are stacked
into ``P[B, n_params]`` and one engine call a step, ``fis.gradient(X, params=P)``, gives every
member's recommended force F and ∂F/∂p at its own state with its own parameters. The AEN
(``a[B, h, n]``, ``b[B, n]``, ``c[B, h]``), the internal reinforcement, the SAM and the ASN
update of :class:`~fuzzyrl.agents.garic.GARIC` (whose docstring has the equations) run on the
stacked arrays, with every option of :class:`~fuzzyrl.agents.garic.GARICConfig` (the ASN's
perturbation, σ's decay within a trial, traces, critic inputs, mirror tying); each member draws
its SAM perturbation from its own generator.

For the GARIC family of rulebases (where the single agent uses its triangle/LMOM kernel)
:class:`_PopulationKernel` computes F and ∂F/∂p of all members at once, on ``P`` itself, with
the single kernel's equations over a leading member axis; other rulebases take the engine's
population gradient. Batched sums may round differently in the last bit, so a member agrees
with its single agent to ~1e-12, not bit for bit.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from fuzzyrl.agents.base import RulebaseLearner
from fuzzyrl.agents.garic import _CENTRE_SPREAD, GARIC, _TriangleLMOMKernel
from fuzzyrl.agents.population import MemberDraws, Population, Transition

Array = np.ndarray

__all__ = ["GARICPopulation"]


class GARICPopulation(Population[GARIC]):
    """``n_agents`` GARIC learners trained together (see the module docstring)."""

    member_class: ClassVar[type[RulebaseLearner]] = GARIC

    def begin(self) -> None:
        B, m = self.n_agents, self.members[0]
        self.P = np.stack([a.fis.params for a in self.members])
        self.aen_a = np.stack([a.aen_a for a in self.members])
        self.aen_b = np.stack([a.aen_b for a in self.members])
        self.aen_c = np.stack([a.aen_c for a in self.members])
        self._groups = m._groups
        # mirror tying: the parameter each one mirrors and the labels' rates (or None, None)
        self._mirror, self._mirror_rate = m._mirror_tying_arrays() or (None, None)
        self._kernel = None if m._kernel is None else _PopulationKernel(m._kernel)
        space = m.action_space
        self._lo = np.asarray(space.low, dtype=np.float64).reshape(-1)
        self._hi = np.asarray(space.high, dtype=np.float64).reshape(-1)
        self._dtype = space.dtype
        self._ones = [1] * B
        self.r_hat = np.zeros(B)
        self.s = np.zeros(B)
        self.decay = np.ones(B)  # sigma_decay^(steps balanced in the member's trial)
        self.prev_v = np.full(B, np.nan)  # nan: the first step of a trial
        self.prev_F = np.full(B, np.nan)
        self.trace = np.zeros_like(self.P)
        self.aen_traces = tuple(np.zeros_like(x) for x in (self.aen_b, self.aen_c, self.aen_a))
        self.stats = np.zeros((3, B))  # steps, Σ r̂, Σ σ of the current episode

    def finish(self) -> None:
        for i, a in enumerate(self.members):
            a.fis.params[:] = self.P[i]
            a.aen_a[...] = self.aen_a[i]
            a.aen_b[...] = self.aen_b[i]
            a.aen_c[...] = self.aen_c[i]

    def start(self, rows: Array, X: Array) -> None:
        for x in (self.r_hat, self.s, self.trace, *self.aen_traces):
            x[rows] = 0.0
        self.decay[rows] = 1.0
        self.prev_v[rows] = self.prev_F[rows] = np.nan
        self.stats[:, rows] = 0.0

    def _sigma(self, V: Array) -> Array:
        """The SAM's σ of every member: of its last r̂, or of its AEN's prediction ``V``."""
        cfg = self.config
        scale = cfg.sigma_scale * self.decay
        if cfg.sam_sigma == "value":
            return scale * np.clip(-V, 0.0, 1.0)
        return scale * np.exp(-np.clip(self.r_hat, -1.0, 1.0))

    def _aen_input(self, X: Array, features: tuple[Array, Array] | None = None) -> Array:
        """AEN inputs [B, n] (with the bias input) of the members' states; ``features`` =
        (memberships, strengths) there, if known."""
        m, kind = self.members[0], self.config.aen_inputs
        if kind == "state":
            f = (X - m._mid) / m._half
        else:
            if features is not None:
                mu, w = features
            elif self._kernel is not None:
                mu, w = self._kernel.features(self.P, X)
            else:
                ev = self.fis.evaluate(X, params=self.P)
                mu, w = ev.memberships, ev.strengths
            f = w if kind == "strengths" else mu
        return np.concatenate([f, np.ones((len(X), 1))], axis=1)

    def _hidden_value(self, U: Array) -> tuple[Array, Array]:
        Y = 1.0 / (1.0 + np.exp(-np.einsum("bhn,bn->bh", self.aen_a, U)))
        return Y, np.einsum("bn,bn->b", self.aen_b, U) + np.einsum("bh,bh->b", self.aen_c, Y)

    def act(self, X: Array) -> Array:
        if self._kernel is not None:
            F, dF, features = self._kernel(self.P, X)
        else:
            g = self.fis.gradient(X, params=self.P)
            F, dF, features = g.outputs[:, 0], g.d_params[:, 0], (g.memberships, g.strengths)
        U = self._aen_input(X, features)
        Y, V = self._hidden_value(U)
        sigma = self._sigma(V)
        rho = self.config.sam_correlation
        s = MemberDraws(self.rngs, self._ones).standard_normal(self.n_agents)
        if rho > 0.0:
            s = rho * self.s + (1.0 - rho * rho) ** 0.5 * s
        self.s = s
        F_applied = F + sigma * s
        self._t = (U, Y, V, F_applied, dF, sigma)
        return np.minimum(np.maximum(F_applied[:, None], self._lo), self._hi).astype(self._dtype)

    def observe(self, t: Transition) -> None:
        cfg = self.config
        U, Y, V, F, dF, sigma = self._t
        r = np.where(t.failure, -1.0, 0.0)
        if cfg.use_aen:
            V1 = self._hidden_value(self._aen_input(t.X_next))[1]
            r_hat = np.where(t.terminated, r - V, r + cfg.gamma * V1 - V)
            es = [U, Y, (Y * (1.0 - Y) * np.sign(self.aen_c))[:, :, None] * U[:, None, :]]
            if cfg.aen_trace > 0.0:
                for trace, e in zip(self.aen_traces, es, strict=True):
                    trace *= cfg.aen_trace
                    trace += e
                es = list(self.aen_traces)
            weights = (self.aen_b, self.aen_c, self.aen_a)
            rates = (cfg.beta, cfg.beta, cfg.beta_h)
            for w, rate, e in zip(weights, rates, es, strict=True):
                w += (rate * r_hat).reshape(-1, *(1,) * (e.ndim - 1)) * e
        else:
            r_hat = r
        s = self.s
        if cfg.asn_perturbation == "force":
            s = s * sigma / cfg.sigma_scale if cfg.sigma_scale > 0.0 else np.zeros_like(s)
        if cfg.dv_dF == "none":
            direction = s
        else:  # 0 on the first step of a trial (nan → 0)
            direction = s * np.nan_to_num(np.sign((V - self.prev_v) * (F - self.prev_F)))
        if cfg.trace > 0.0:
            self.trace *= cfg.trace
            self.trace += ((1.0 - cfg.trace) * direction)[:, None] * dF
            self._update_asn(r_hat, self.trace)
        else:
            self._update_asn(r_hat * direction, dF)
        self.prev_v, self.prev_F = V, F
        self.r_hat = r_hat
        self.decay *= cfg.sigma_decay
        self.stats += [np.ones_like(r_hat), r_hat, sigma]

    def _update_asn(self, gain: Array, dF: Array) -> None:
        """:meth:`GARIC._update_asn` for the members whose ``gain`` is not 0."""
        rows = np.flatnonzero(gain)
        if not len(rows):
            return
        gain, dF = gain[rows], dF[rows]
        if self._mirror is not None:  # the whole step, then its mirror-symmetric part
            step = (dF.reshape(len(rows), -1, 3) @ _CENTRE_SPREAD) * (
                gain[:, None, None] * self._mirror_rate
            )
            step = step.reshape(len(rows), -1)
            self.P[rows] += 0.5 * (step - step[:, self._mirror])
        for group in self._groups:
            sl = group.slice
            if group.triangles:
                P = self.P[rows, sl].reshape(len(rows), -1, 3)
                if self._mirror is None:
                    P += (dF[:, sl].reshape(P.shape) @ _CENTRE_SPREAD) * (
                        gain[:, None, None] * group.rate
                    )
                np.minimum(P[..., 0], P[..., 1] - group.min_spread, out=P[..., 0])
                np.maximum(P[..., 2], P[..., 1] + group.min_spread, out=P[..., 2])
                self.P[rows, sl] = P.reshape(len(rows), -1)
            else:
                self.P[rows, sl] += (gain[:, None] * group.rate) * dF[:, sl]

    def end(self, rows: Array) -> None:
        self.prev_v[rows] = self.prev_F[rows] = np.nan

    def metrics(self, i: int) -> dict[str, float]:
        n, r_hat, sigma = self.stats[:, i]
        n = max(n, 1.0)
        return {"mean_r_hat": float(r_hat / n), "mean_sigma": float(sigma / n)}


class _PopulationKernel:
    """F [B] and ∂F/∂p [B, n_params] of every member for the GARIC family of rulebases.

    The equations of :class:`~fuzzyrl.agents.garic._TriangleLMOMKernel` (whose compiled
    constants it reads) with a leading member axis: antecedent triangles ``a, b, c [B, n_t]``
    and consequent triangles from each member's row of ``P``.
    """

    def __init__(self, single: _TriangleLMOMKernel):
        self.k1 = single
        self.n_t = single.a.size

    def _forward(self, P: Array, X: Array) -> tuple[Array, ...]:
        """(a, b, x − a, c − x, 1/(b−a), 1/(c−b), μ ⊕ sentinel, G, e, Σe, w_raw, w)."""
        k1 = self.k1
        T = P[:, k1.in_slice].reshape(len(P), -1, 3)
        a, b, c = T[..., 0], T[..., 1], T[..., 2]
        x = np.minimum(np.maximum(X[:, k1.vars], k1.lo), k1.hi)
        xa, cx = x - a, c - x
        il, ir = 1.0 / (b - a), 1.0 / (c - b)
        me = np.full((len(P), self.n_t + 1), 1000.0)
        np.maximum(np.minimum(xa * il, cx * ir), 0.0, out=me[:, :-1])
        G = me[:, k1.ant_idx]  # [B, R, S]
        if k1.softmin:
            e = np.exp(G * -k1.k)
            se = e.sum(axis=2)
            w_raw = (G * e).sum(axis=2) / se
        else:
            e = se = None
            w_raw = G.min(axis=2)
        w = w_raw if k1.weights is None else w_raw * k1.weights
        return a, b, xa, cx, il, ir, me, G, e, se, w_raw, w

    def features(self, P: Array, X: Array) -> tuple[Array, Array]:
        """Memberships [B, n_terms] and rule strengths [B, n_rules] of the members' states."""
        *_, me, _, _, _, _, w = self._forward(P, X)
        return me[:, :-1], w

    def __call__(self, P: Array, X: Array) -> tuple[Array, Array, tuple[Array, Array]]:
        """F [B], ∂F/∂p [B, n_params] and (memberships, strengths) of the members' states."""
        k1 = self.k1
        B = len(P)
        a, b, xa, cx, il, ir, me, G, e, se, w_raw, w = self._forward(P, X)
        MH = P[:, k1.out_slice].reshape(B, -1, 3)[:, k1.cterm] @ k1._mid_half  # [B, R, 2]
        half = MH[..., 1]
        z = MH[..., 0] + w * half
        S = w.sum(axis=1)
        grad = np.zeros(P.shape)
        fired = S > 0.0
        S = np.where(fired, S, 1.0)
        F = np.where(fired, (w * z).sum(axis=1) / S, k1.default)
        dF_dw = (z - F[:, None] + w * half) / S[:, None]
        if k1.weights is not None:
            dF_dw *= k1.weights
        kw = w / S[:, None]
        grad[:, k1.out_slice] = (
            (kw @ k1.onehot.T)[..., None] * k1._c1 + ((w * kw) @ k1.onehot.T)[..., None] * k1._c2
        ).reshape(B, -1)
        if k1.softmin:
            J = e * (1.0 - k1.k * (G - w_raw[..., None])) * (dF_dw / se)[..., None]
        else:
            J = np.zeros_like(G)
            np.put_along_axis(J, G.argmin(axis=2)[..., None], dF_dw[..., None], axis=2)
        g = J.reshape(B, -1) @ k1.scatter  # [B, n_t]
        xb = xa - (b - a)
        gl = ((xa > 0.0) & (xb < 0.0)) * (g * il * il)
        gr = ((xb >= 0.0) & (cx > 0.0)) * (g * ir * ir)
        dmu = grad[:, k1.in_slice].reshape(B, -1, 3)
        dmu[..., 0] = gl * xb
        dmu[..., 1] = gr * cx - gl * xa
        dmu[..., 2] = gr * xb
        grad[~fired] = 0.0
        return F, grad, (me[:, :-1], w)
