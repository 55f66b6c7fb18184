"""The engine's fast path for triangle labels, ``softmin``/``min`` and the LMOM defuzzifier.

GARIC's family of rulebases (Berenji & Khedkar 1992): one output, every label a triangle with
non-zero spreads, ``softmin`` or ``min`` conjunction, ``lmom`` defuzzifier, no hedges, no ``or``
rules, one consequent a rule (rule weights allowed). For them :class:`CompiledFIS
<fuzzyrl.fuzzy.compiled.CompiledFIS>` computes ``evaluate`` and ``gradient`` here, straight on the
parameter vector: the same equations as the general path, written for this one family in fewer
numpy calls (no per-family dispatch, no [B, n_out, ·] intermediates, the LMOM values of the
rules from one product with the consequents' triangles). It serves one state ``x[n_inputs]``
with one parameter vector, a batch ``X[B, n_inputs]`` with one vector, and a population
``X[B, n_inputs]`` with one parameter row a state (``params=[B, n_params]``) alike: every array
carries the leading axes of its arguments.

Equations (with μ_t(x) = max(0, min((x − a)/(b − a), (c − x)/(c − b))) the triangles (a, b, c)):

* rule strength: softmin ``w = Σ_s μ_s e^{−k μ_s} / Σ_s e^{−k μ_s}`` over the rule's antecedent
  slots, or ``min``; times the rule weight;
* LMOM value of rule r with consequent (a, b, c): ``z_r = ½(a + c) + w_r (b − ½(a + c))``;
  output ``F = Σ w_r z_r / Σ w_r``, the output's default where no rule fires (Σ w = 0);
* ∂F/∂w_r = (z_r − F + w_r ∂z_r/∂w_r) / Σ w, ∂F/∂(a, b, c) of a consequent = Σ over its rules
  of (w_r / Σ w) (½(1 − w_r), w_r, ½(1 − w_r)); antecedents through the conjunction's slot
  Jacobian (softmin: ``e_s (1 − k (μ_s − w)) / Σ e``; min: 1 at the smallest slot) and
  ∂μ/∂(a, b, c) of the side of the triangle x is on (0 elsewhere, as the general path's).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from fuzzyrl.fuzzy.compiled import CompiledFIS

Array = np.ndarray

#: (a, b, c) of a consequent → (½(a + c), b − ½(a + c)): the LMOM value's constant and slope in w
_MID_HALF = np.array([[0.5, -0.5], [0.0, 1.0], [0.5, -0.5]])
#: ∂z/∂(a, b, c) = _C1 + w _C2
_C1 = np.array([0.5, 0.0, 0.5])
_C2 = np.array([-0.5, 1.0, -0.5])


class TriangleLMOM:
    """``evaluate`` and ``gradient`` of a compiled rulebase of GARIC's family (module docstring).

    Built by :meth:`build` from the compiled structure; :meth:`applies` tells, for a parameter
    vector or rows, whether every label has non-zero spreads (else the general path runs).
    """

    def __init__(self, fis: CompiledFIS):
        block, out = fis.blocks[0], fis.outputs[0]
        self.n_terms = fis.n_terms
        self.in_slice = block.param_slice
        self.out_slice = out.blocks[0].param_slice
        self.vars = fis._block_vars[0]
        self.ant_idx = fis.ant_idx
        #: the softmin weights of unused slots are zeroed by this mask (None: every slot used)
        self.used = None if fis._full_slots else fis.used.astype(float)
        self.weights = fis.weights if fis._weighted else None
        self.softmin = fis.conjunction == "softmin"
        self.k = fis.softmin_k
        self.scatter = fis._scatter  # [R*S, n_terms]: slot → its term
        self.term_input = fis._term_input  # [n_terms, n_inputs]: term → its input
        self.cterm = np.empty(fis.n_rules, dtype=np.intp)  # consequent term of each rule
        self.cterm[out.rules] = out.cterm
        self.rule_term = np.zeros((out.n_terms, fis.n_rules))  # term × rule, one-hot
        self.rule_term[self.cterm, np.arange(fis.n_rules)] = 1.0
        self.default = out.default
        self.n_params = fis.params.size

    @classmethod
    def build(cls, fis: CompiledFIS) -> TriangleLMOM | None:
        """The fast path of ``fis`` when its structure is of GARIC's family, else None."""
        if fis.n_outputs != 1 or len(fis.blocks) != 1 or fis.n_rules == 0:
            return None
        out = fis.outputs[0]
        if out.defuzzifier != "lmom" or len(out.blocks) != 1 or out.linear is not None:
            return None
        if not (out.one_each and out.all_rules_here):
            return None
        if fis.blocks[0].family.shape != "triangle" or out.blocks[0].family.shape != "triangle":
            return None
        if fis.conjunction not in ("softmin", "min") or fis._has_hedges or fis._any_or:
            return None
        if fis.n_input_params + out.blocks[0].n * 3 != fis.params.size:
            return None
        return cls(fis)

    @staticmethod
    def applies(theta: Array) -> bool:
        """Every triangle of ``theta`` ([n_params] or [B, n_params]) has a < b < c."""
        T = theta.reshape(*theta.shape[:-1], -1, 3)
        return bool((T[..., 1:] > T[..., :-1]).all())

    def _forward(self, theta: Array, x: Array) -> tuple[Array, ...]:
        """(x − a, c − x, b − a, 1/(b − a), 1/(c − b), μ, G, e, Σe, w before and after the rule
        weights) of clipped inputs ``x[..., n_inputs]``."""
        T = theta[..., self.in_slice].reshape(*theta.shape[:-1], -1, 3)
        a, b, c = T[..., 0], T[..., 1], T[..., 2]
        xv = x[..., self.vars]
        xa, cx, ba = xv - a, c - xv, b - a
        il, ir = 1.0 / ba, 1.0 / (c - b)
        me = np.ones((*np.broadcast_shapes(xa.shape, a.shape)[:-1], self.n_terms + 1))
        np.maximum(np.minimum(xa * il, cx * ir), 0.0, out=me[..., :-1])
        G = me[..., self.ant_idx]  # [..., R, S]; unused slots read 1, as the general path's
        if self.softmin:
            e = np.exp(G * -self.k)
            if self.used is not None:
                e *= self.used
            se = np.add.reduce(e, axis=-1)
            w_raw = np.add.reduce(G * e, axis=-1) / se
        else:
            e = se = None
            w_raw = G.min(axis=-1)
        w = w_raw if self.weights is None else w_raw * self.weights
        return xa, cx, ba, il, ir, me[..., :-1], G, e, se, w_raw, w

    def _output(self, theta: Array, w: Array) -> tuple[Array, ...]:
        """(F, fired, Σw (1 where none fired), z, ∂z/∂w) of the weighted strengths w [..., R]."""
        P = theta[..., self.out_slice].reshape(*theta.shape[:-1], -1, 3)
        MH = np.take(P, self.cterm, axis=-2) @ _MID_HALF  # [..., R, 2]
        half = MH[..., 1]
        z = MH[..., 0] + w * half
        S = w @ np.ones(w.shape[-1])
        fired = S > 0.0
        S = np.where(fired, S, 1.0)
        F = np.where(fired, np.einsum("...r,...r->...", w, z) / S, self.default)
        return F, fired, S, z, half

    def strengths(self, theta: Array, x: Array) -> tuple[Array, Array]:
        """(memberships [..., n_terms], weighted rule strengths [..., R]) of clipped inputs."""
        forward = self._forward(theta, x)
        return forward[5], forward[-1]

    def evaluate(self, theta: Array, x: Array) -> tuple[Array, Array, Array, Array]:
        """(F [...], fired [...], memberships [..., n_terms], strengths [..., R]) of clipped
        inputs."""
        mu, w = self.strengths(theta, x)
        F, fired, *_ = self._output(theta, w)
        return F, fired, mu, w

    def gradient(self, theta: Array, x: Array) -> tuple[Array, ...]:
        """(F, fired, ∂F/∂params [..., n_params], ∂F/∂x [..., n_inputs] (clipped inputs: the
        caller zeroes the clipped ones), memberships, strengths) of clipped inputs."""
        xa, cx, ba, il, ir, mu, G, e, se, w_raw, w = self._forward(theta, x)
        F, fired, S, z, half = self._output(theta, w)
        lead = w.shape[:-1]
        grad = np.zeros((*lead, self.n_params))
        dF_dw = (z - F[..., None] + w * half) / S[..., None]
        dF_dw *= fired[..., None]
        if self.weights is not None:
            dF_dw *= self.weights
        kw = w * (fired / S)[..., None]  # ∂F/∂z_r = w_r / Σ w
        grad[..., self.out_slice] = (
            (kw @ self.rule_term.T)[..., None] * _C1
            + ((w * kw) @ self.rule_term.T)[..., None] * _C2
        ).reshape(*lead, -1)
        if self.softmin:
            J = e * (1.0 - self.k * (G - w_raw[..., None])) * (dF_dw / se)[..., None]
        else:
            J = np.zeros(G.shape)
            np.put_along_axis(J, G.argmin(axis=-1)[..., None], dF_dw[..., None], axis=-1)
        g = J.reshape(*lead, -1) @ self.scatter  # ∂F/∂μ_t [..., n_terms]
        xb = xa - ba
        gl = ((xa > 0.0) & (xb < 0.0)) * g * il  # ∂F/∂μ times the slope of the side x is on
        gr = ((xb >= 0.0) & (cx > 0.0)) * g * ir
        dmu = grad[..., self.in_slice].reshape(*lead, -1, 3)
        dmu[..., 0] = gl * il * xb
        dmu[..., 1] = gr * ir * cx - gl * il * xa
        dmu[..., 2] = gr * ir * xb
        d_x = (gl - gr) @ self.term_input
        return F, fired, grad, d_x, mu, w
