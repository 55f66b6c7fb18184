"""GARIC: Generalized Approximate Reasoning-based Intelligent Control.

Berenji & Khedkar (1992), "Learning and tuning fuzzy logic controllers through reinforcements",
IEEE Trans. Neural Networks 3(5) — as summarised in ``spec/algorithms.md`` §2 and the fuzzy RL
tutorial (seed ``001``). GARIC learns from a failure signal only: r = −1 on failure, 0 otherwise.
Marks: **[paper]** what the sources give; **[ours]** every choice they leave open.

Action Selection Network (ASN)
    The compiled rulebase (:attr:`fis`): memberships of triangular labels, rule strengths
    by softmin ``w = Σ μ_i e^{-k μ_i} / Σ e^{-k μ_i}`` [paper], consequent values by the local mean
    of maximum ``z_r = c_C + ½ (s_R − s_L)(1 − w_r)`` [paper] and ``F = Σ w_r z_r / Σ w_r``
    [paper]. Any conjunction and defuzzifier with analytic gradients work (``min`` is the
    ablation); labels need not be triangles for the generic path.

Action Evaluation Network (AEN)
    ``y_i = g(Σ_j a_ij x_j)``, ``v = Σ_j b_j x_j + Σ_i c_i y_i``, g the logistic sigmoid [paper].
    Inputs [ours], plus a constant bias input 1 [ours]: ``aen_inputs="state"`` — the rulebase's
    inputs scaled to [−1, 1] by their ranges (the paper's "state variables"); ``"memberships"`` —
    the ASN's layer-2 label memberships of the state; ``"strengths"`` — its layer-3 rule
    strengths. The fuzzy features give the critic a local, box-like view of the state (as the
    boxes of Barto et al.'s ACE); with the scaled state it learns an asymmetric, nearly linear
    value from the first failures and the ASN does not learn (see the project notes).
    ``hidden`` = 5 units [ours, Anderson 1989's value]; weights initialised uniform on
    ``±init_scale`` from the agent's RNG [ours]. ``aen_trace`` > 0 gives the AEN updates
    eligibility traces, TD(λ) [ours; 0 is the paper's TD(0)].

Internal reinforcement [paper]
    ``r̂[t+1] = 0`` at the start of a trial; ``r[t+1] − v[t,t]`` when the env *terminates* (a
    failure: nothing is bootstrapped from the terminal state); ``r[t+1] + γ v[t,t+1] − v[t,t]``
    otherwise — also on a truncation (the success horizon is a time limit, Gymnasium's meaning),
    where ``v[t,t+1]`` is the weights of time t applied to the state at t+1. The failure signal
    is ``info["failure"]`` when the env gives it, else ``terminated`` [ours].
    AEN updates [paper]: ``b_j += β r̂ x_j[t]``, ``c_i += β r̂ y_i[t]``,
    ``a_ij += β_h r̂ y_i(1−y_i) sgn(c_i) x_j[t]`` (``c_i`` before its own update [ours]).
    With ``use_aen=False`` (ablation) r̂ = r.

Stochastic Action Modifier (SAM)
    ``F' ~ N(F, σ)`` with ``σ = sigma_scale · exp(−r̂[t−1])`` [the exp form: paper; the scale in
    newtons: ours; r̂ clipped to [−1, 1] there: ours], perturbation ``s = (F' − F)/σ`` [paper];
    the env receives F' clipped to the action space [ours]. ``sam_correlation`` ρ > 0 draws
    correlated perturbations ``s_t = ρ s_{t−1} + √(1−ρ²) ε_t`` [ours; 0 is the paper's].
    ``sigma_decay`` d < 1 multiplies σ by d^n, n the steps balanced so far in the trial [ours;
    1 is the paper's].

ASN learning [paper's working rule, spec §2]
    ``Δp = η r̂[t+1] s[t] sgn(∂v/∂F) ∂F/∂p``, with ``∂F/∂p`` analytic at the state of time t
    (through the LMOM and the softmin, :meth:`CompiledFIS.gradient`) and ``∂v/∂F`` estimated by
    the instantaneous ratio ``(v[t,t] − v[t−1,t−1]) / (F'(t) − F'(t−1))`` of the applied actions
    [which F: ours]; only its sign is used, and it is 0 (no update) on the first step of a trial
    and when either difference is 0 [ours]. ``dv_dF="none"`` drops the factor [ours]: then
    ``r̂ s`` alone estimates ∂v/∂F (the SAM's perturbation correlated with the critic's
    surprise), which is what learns in our runs — the ratio's sign follows the state's drift more
    than the action's effect. ``trace`` λ > 0 replaces ``s ∂F/∂p`` by its eligibility trace
    ``e ← λ e + (1 − λ) s sgn(∂v/∂F) ∂F/∂p`` (as Barto et al.'s ASE) [ours; 0 is the paper's]:
    the force acts on θ only through θ̇, a step later, so a one-step rule credits the wrong
    actions. The example takes λ = 0.9, Barto et al. (1983)'s δ for the ASE: with the cart-pole's
    explicit Euler step the failure at t+1 is decided by the state at t, so the perturbation of
    the failing step cannot have caused it, yet the failure's r̂ = r − v is the largest of a
    trial and a trace of λ = 0.5 gives that step half of it — several newtons on one label from
    one failure (in our runs one such step turned PL negative); λ = 0.9 leaves it a tenth and
    spreads the credit over the ~10 steps in which a push reaches θ through θ̇.
    ``asn_perturbation="force"`` replaces ``s`` in the rule by ``(F' − F)/sigma_scale``, the
    applied perturbation in units of the SAM's scale [ours; ``"s"`` is the paper's]: the paper's
    ``s`` keeps unit variance however small σ gets, so where the critic predicts no failure
    (σ → 0 in the SRV form) ``η r̂ s`` still moves the labels at full size, a random walk
    uncorrelated with any exploration; scaled by σ the update fades with the exploration it
    correlates (with ``eta=0.8`` and ``trace=0.5``, the example's protocol: 7/10 seeds instead
    of 3/10).
    Rates are taken in coordinates where every variable's range has width 1 (see
    :func:`_update_groups`) [ours].
    p ranges over the consequent labels (rate ``eta``) and the antecedent labels (rate
    ``eta_antecedent``) [separate rates: ours]. A triangle (a, b, c) is learnt as centre and
    spreads ``(c_C, s_L, s_R) = (b, b − a, c − b)`` [paper]: the engine's (a, b, c) gradient is
    carried over by the chain rule, ``∂F/∂c_C = ∂a + ∂b + ∂c``, ``∂F/∂s_L = −∂a``,
    ``∂F/∂s_R = ∂c``, and the step in (c_C, s_L, s_R) mapped back to (a, b, c). Labels stay valid
    (a ≤ b ≤ c) by clipping each spread at ``min_spread`` × the variable's range width after each
    update [ours]. Other term shapes (generic path) take the plain gradient step.

Speed
    For the GARIC family of rulebases — every label a triangle with non-zero spreads, one output,
    ``softmin`` or ``min`` conjunction, ``lmom`` defuzzifier, no hedges, ``or`` or rule weights —
    one state's output and gradient are computed by :class:`_TriangleLMOMKernel` straight on the
    engine's parameter vector (the same numbers as :meth:`CompiledFIS.gradient`, which is the
    generic path; a test checks they agree).

What limits learning on the cart-pole [ours; the measurements are in the project notes, e4]
    Runs that fail end in a *lean-and-run* state: the ASN's output at the upright state,
    ``b = F(0)`` (mostly the ZE consequent, which fires wherever the pole is up), has drifted
    off zero, and with an angle gain ``K = ∂F/∂θ`` the pole settles at the lean
    ``θ* ≈ −b / (K − (m_c + m_p) g)`` (10.8 N/rad) while the cart accelerates at ``g tan θ*``
    toward the edge — with b ≈ 2 N and K ≈ 50 N/rad, θ* ≈ 0.05 rad, just outside VS1 where the
    cart-centring rules fire, and the track's end in ~150 steps. The per-step ASN update keeps
    the drift going: a push toward the centre improves the critic's view of ẋ at once, while the
    closed loop answers it by leaning the pole the other way (non-minimum phase), so ``r̂ s``
    rewards the pushes that feed b; exploration in safe states feeds it everywhere (a floor under
    the SRV σ of 0.1 · sigma_scale makes every seed fail this way). The SRV σ, which vanishes
    where the critic predicts no failure, stops that learning once trials get long; seeds whose
    gains were still marginal (K near 10.8 N/rad on one side) then balance their own trial but
    not a replay from another start.

Mirror tying [ours]
    The cart-pole is symmetric under (x, ẋ, θ, θ̇, F) → (−x, −ẋ, −θ, −θ̇, −F), and so are the 13
    rules: each has its mirror rule (:func:`mirror_map` finds the label map from the rules and
    the signs of the labels' peaks). ``mirror_tying=True`` applies each ASN step symmetrised,
    ``Δ_sym(label) = ½ (Δ(label) + R Δ(mirror label))`` with R (Δa, Δb, Δc) = (−Δc, −Δb, −Δa),
    so a mirror pair moves as mirror images from its own (detuned, not symmetric) start and a
    self-mirror label (ZE, ZE1, VS1, …) changes only symmetrically about its centre: the centre
    of ZE stays at 0 and its LMOM value with it, and learning cannot build the bias b above —
    the trap's cause, not a symptom of it: at the upright state only ZE's rule fires, so
    F(0) = 0 throughout. The pairs keep their start's asymmetry (the detuning's jitter, at most
    a few tenths of a newton), which learning does not grow. The smallest spread is still
    clipped label by label, so a pair's feet can differ by that clip. With the example's
    settings: 10/10 seeds 0–9 (trials 8–13), 10/10 held-out seeds 10–19 (8–21) and 20/20
    seeds 20–39 (8–19), every tuned base replaying 100 000 steps (untied: 8/10, 6/10 and 12/20;
    the project notes, e4c).

Detuning and trials to success
    :func:`detune` shrinks the consequent labels (centres and spreads) by factors drawn from the
    seed, so that an experiment starts from a base that fails within 100 steps [ours].
    *Trials to success* (:func:`trials_to_success`): the number of failed trials before the
    first trial that is balanced up to the horizon (the env truncates it) — 0 when the first
    trial succeeds, None when no trial within the budget succeeds.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from fuzzyrl.agents.base import LearnerConfig, RulebaseLearner
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import RuleBase

Array = np.ndarray

#: (a, b, c) gradient → (a, b, c) step of a gradient step taken in (c_C, s_L, s_R):
#: Δa = Δc_C − Δs_L, Δb = Δc_C, Δc = Δc_C + Δs_R with Δ(c_C, s_L, s_R) = (ga+gb+gc, −ga, gc).
_CENTRE_SPREAD = np.array([[2.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 2.0]])


@dataclasses.dataclass
class GARICConfig(LearnerConfig):
    """GARIC's hyper-parameters.

    The sources publish none of the numbers: every default is [ours], chosen on the cart-pole
    (the defaults are the configuration of ``examples/garic_cartpole.yaml``, except that the
    example sets ``asn_perturbation="force"``, ``trace=0.9``, ``eta=1.2`` and
    ``mirror_tying=True``; the defaults stay
    those GARIC-Q's societies were measured with. ``GARICPopulation`` and MULTI-GARIC-Q's
    hypothetical steps follow every option). The paper's
    literal ASN rule is ``dv_dF="sign", trace=0.0, aen_inputs="state", sam_sigma="r_hat"``.
    """

    gamma: float = 0.98  #: discount of the internal reinforcement [ours]
    beta: float = 0.1  #: AEN output-layer rate [ours]
    beta_h: float = 0.06  #: AEN hidden-layer rate [ours]
    hidden: int = 5  #: AEN hidden units [ours, Anderson 1989's value]
    init_scale: float = 0.1  #: AEN initial weights uniform on ±init_scale [ours]
    eta: float = 0.3  #: ASN rate of the consequent labels (normalised units) [ours]
    eta_antecedent: float = 0.01  #: ASN rate of the antecedent labels (normalised units) [ours]
    #: correlation ρ of successive SAM perturbations, s_t = ρ s_{t−1} + √(1−ρ²) ε_t (0: the
    #: paper's independent draws) [ours]
    sam_correlation: float = 0.0
    sigma_scale: float = 3.5  #: SAM σ scale, newtons [ours]
    #: "r_hat": σ = sigma_scale · exp(−r̂[t−1]) (the paper's); "value": σ = sigma_scale ·
    #: clip(−v[t,t], 0, 1), decreasing in the AEN's prediction (Gullapalli's SRV) [ours]
    sam_sigma: str = "value"
    #: σ is also multiplied by sigma_decay^n, n the steps balanced so far in the trial (1: no
    #: decay, the paper's) [ours]
    sigma_decay: float = 1.0
    #: "sign": the paper's sgn of the estimated ∂v/∂F; "none": drop it (r̂ s estimates ∂v/∂F)
    dv_dF: str = "none"
    #: decay λ of an eligibility trace of the ASN update (0: the paper's rule) [ours]
    trace: float = 0.5
    #: the perturbation the ASN update correlates with r̂: "s" (the paper's s = (F' − F)/σ) or
    #: "force" ((F' − F)/sigma_scale: the applied perturbation in units of the SAM scale, so
    #: the update fades with σ instead of turning into a random walk) [ours]
    asn_perturbation: str = "s"
    #: decay λ of eligibility traces of the AEN updates (TD(λ); 0: the paper's TD(0)) [ours]
    aen_trace: float = 0.0
    use_aen: bool = True  #: False: r̂ = r, no critic (ablation)
    #: AEN inputs: "state" (the rulebase's inputs scaled to [-1, 1], the paper's),
    #: "memberships" (the ASN's layer-2 label memberships) or "strengths" (its rule strengths)
    aen_inputs: str = "memberships"
    learn_consequents: bool = True
    learn_antecedents: bool = True
    min_spread: float = 0.001  #: smallest label spread, × the variable's range width [ours]
    #: apply every ASN step symmetrised over the rulebase's mirror map (:func:`mirror_map`): a
    #: label's step is the mean of its own step and its mirror label's step reflected, so
    #: learning cannot create a force bias at the upright state, the cause of the lean-and-run
    #: trap (module docstring, "Mirror tying"); needs triangle labels, ranges symmetric about 0
    #: and mirror-symmetric rules [ours]
    mirror_tying: bool = False

    def __post_init__(self) -> None:
        if self.dv_dF not in ("sign", "none"):
            raise ValueError(f"dv_dF must be 'sign' or 'none', got {self.dv_dF!r}")
        if self.aen_inputs not in ("state", "memberships", "strengths"):
            raise ValueError(
                f"aen_inputs must be 'state', 'memberships' or 'strengths', got {self.aen_inputs!r}"
            )
        if self.sam_sigma not in ("r_hat", "value"):
            raise ValueError(f"sam_sigma must be 'r_hat' or 'value', got {self.sam_sigma!r}")
        if self.asn_perturbation not in ("s", "force"):
            raise ValueError(
                f"asn_perturbation must be 's' or 'force', got {self.asn_perturbation!r}"
            )
        if self.hidden < 1:
            raise ValueError(f"hidden must be at least 1, got {self.hidden}")


class GARIC(RulebaseLearner):
    """GARIC: fuzzy actor (ASN) tuned by a neural critic (AEN) through a stochastic modifier."""

    name = "garic"
    config_class = GARICConfig
    config: GARICConfig

    def _setup(self) -> None:
        cfg = self.config
        fis = self.fis
        if fis.n_outputs != 1:
            raise ValueError(f"GARIC drives one output, the rulebase has {fis.n_outputs}")
        low = np.asarray(self.action_space.low, dtype=np.float64).reshape(-1)
        high = np.asarray(self.action_space.high, dtype=np.float64).reshape(-1)
        if low.size != 1:
            raise ValueError(f"GARIC needs a one-dimensional Box action space, got {low.size}")
        self._lo, self._hi = low, high  # the action box (garic_population reads them)
        self._lo0, self._hi0 = float(low[0]), float(high[0])
        self._dtype = self.action_space.dtype
        # AEN on inputs scaled to [-1, 1] by the rulebase ranges, plus a bias input
        self._mid = 0.5 * (fis.lo + fis.hi)
        self._half = 0.5 * (fis.hi - fis.lo)
        n = {"state": fis.n_inputs, "memberships": fis.n_terms, "strengths": fis.n_rules}[
            cfg.aen_inputs
        ] + 1
        s = cfg.init_scale
        self.aen_a = self.rng.uniform(-s, s, (cfg.hidden, n))
        self.aen_b = self.rng.uniform(-s, s, n)
        self.aen_c = self.rng.uniform(-s, s, cfg.hidden)
        self._groups = _update_groups(fis, cfg)
        self._mirror_tying: tuple[Array, Array] | None = None  # built at the first step
        self._kernel = _TriangleLMOMKernel.build(fis)
        self._reset_trial()
        self._stats = _EpisodeStats()

    # -- networks -------------------------------------------------------------------------------
    def _aen_input(self, x: Array, features: tuple[Array, Array] | None = None) -> Array:
        """AEN inputs at ``x``; ``features`` = (memberships, strengths) there, if known."""
        kind = self.config.aen_inputs
        if kind != "state":
            if features is None:
                features = self._features(x)
            f = features[1] if kind == "strengths" else features[0]
            u = np.empty(f.size + 1)
            u[:-1] = f
        else:
            u = np.empty(x.size + 1)
            u[:-1] = (x - self._mid) / self._half
        u[-1] = 1.0
        return u

    def _hidden(self, u: Array) -> Array:
        return 1.0 / (1.0 + np.exp(-(self.aen_a @ u)))

    def _value(self, u: Array, y: Array) -> float:
        return float(self.aen_b @ u + self.aen_c @ y)

    def _features(self, x: Array) -> tuple[Array, Array]:
        """Memberships and rule strengths at one state."""
        if self._kernel is not None:
            return self._kernel.features(x)
        ev = self.fis.evaluate(x[None, :])
        return ev.memberships[0], ev.strengths[0]

    def _asn(self, x: Array) -> tuple[float, Array, tuple[Array, Array]]:
        """Recommended force F, ∂F/∂params and (memberships, strengths) at one state."""
        if self._kernel is not None:
            return self._kernel(x)
        g = self.fis.gradient(x[None, :])
        return float(g.outputs[0, 0]), g.d_params[0, 0], (g.memberships[0], g.strengths[0])

    def _sigma(self, v: float) -> float:
        """The SAM's σ: of the last r̂ (the paper's) or of the AEN's prediction v (SRV)."""
        scale = self.config.sigma_scale * self._decay
        if self.config.sam_sigma == "value":
            return scale * min(max(-v, 0.0), 1.0)
        # exp(−r̂) with r̂ clipped to [−1, 1]: σ within sigma_scale · [1/e, e] [the clip: ours]
        return scale * float(np.exp(-min(max(self._r_hat, -1.0), 1.0)))

    def _reset_trial(self) -> None:
        self._r_hat = 0.0  # r̂ = 0 at the start of a trial [paper]
        self._decay = 1.0  # sigma_decay^(steps balanced in this trial)
        self._s = 0.0
        self._prev_v: float | None = None
        self._prev_F: float | None = None
        self._t: dict[str, Any] = {}
        self._trace = np.zeros(self.fis.params.size)
        self._aen_traces = (
            np.zeros_like(self.aen_b),
            np.zeros_like(self.aen_c),
            np.zeros_like(self.aen_a),
        )

    # -- hooks ----------------------------------------------------------------------------------
    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self._reset_trial()
        self._stats = _EpisodeStats()

    def act(self, obs: Any) -> Array:
        x = self.inputs(obs)
        F, dF, features = self._asn(x)
        u = self._aen_input(x, features)
        y = self._hidden(u)
        v = self._value(u, y)
        sigma = self._sigma(v)
        rho = self.config.sam_correlation
        s = float(self.rng.standard_normal())
        if rho > 0.0:
            s = rho * self._s + (1.0 - rho * rho) ** 0.5 * s
        self._s = s
        F_applied = F + sigma * s
        self._t = {"u": u, "y": y, "v": v, "F": F_applied, "s": s, "dF": dF, "sigma": sigma}
        return self._action(F_applied)

    def _action(self, F: float) -> Array:
        """F clipped to the (one-dimensional) action box, in the space's dtype."""
        return np.array([min(max(F, self._lo0), self._hi0)], dtype=self._dtype)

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
        cfg = self.config
        t = self._t
        failure = bool(info.get("failure", terminated))
        r = -1.0 if failure else 0.0
        v_tt = t["v"]
        if not cfg.use_aen:
            r_hat = r
        elif terminated:
            r_hat = r - v_tt
        else:
            u1 = self._aen_input(self.inputs(next_obs))
            r_hat = r + cfg.gamma * self._value(u1, self._hidden(u1)) - v_tt
        if cfg.use_aen:
            y = t["y"]
            eb, ec, ea = t["u"], y, (y * (1.0 - y) * np.sign(self.aen_c))[:, None] * t["u"]
            if cfg.aen_trace > 0.0:
                lam = cfg.aen_trace
                for trace, e in zip(self._aen_traces, (eb, ec, ea), strict=True):
                    trace *= lam
                    trace += e
                eb, ec, ea = self._aen_traces
            if r_hat != 0.0:
                self.aen_b += (cfg.beta * r_hat) * eb
                self.aen_c += (cfg.beta * r_hat) * ec
                self.aen_a += (cfg.beta_h * r_hat) * ea
        s_t = t["s"]
        if cfg.asn_perturbation == "force":
            s_t = s_t * t["sigma"] / cfg.sigma_scale if cfg.sigma_scale > 0.0 else 0.0
        direction = s_t * self._dv_dF_sign(v_tt, t["F"])
        if cfg.trace > 0.0:
            self._trace *= cfg.trace
            self._trace += (1.0 - cfg.trace) * direction * t["dF"]
            if r_hat != 0.0:
                self._update_asn(r_hat, self._trace)
        elif r_hat * direction != 0.0:
            self._update_asn(r_hat * direction, t["dF"])
        self._prev_v, self._prev_F = v_tt, t["F"]
        self._r_hat = r_hat
        self._decay *= cfg.sigma_decay
        self._stats.add(r_hat, t["sigma"])

    def _dv_dF_sign(self, v: float, F: float) -> float:
        if self.config.dv_dF == "none":
            return 1.0
        if self._prev_v is None:
            return 0.0
        return float(np.sign((v - self._prev_v) * (F - self._prev_F)))

    def _mirror_tying_arrays(self) -> tuple[Array, Array] | None:
        """Mirror tying's (permutation, rate), None without tying [ours].

        The permutation gives the parameter whose negation mirrors each parameter
        (:func:`_mirror_permutation`); the rate is each label's, ``[n_labels, 1]`` (0 for labels
        not learnt). Built at the first learning step, from the base learning starts from (a
        replay of a tuned base, which does not learn, never needs its map).
        """
        if self.config.mirror_tying and self._mirror_tying is None:
            rate = np.zeros((self.fis.params.size // 3, 1))  # every label a triangle
            for group in self._groups:
                rate[group.slice.start // 3 : group.slice.stop // 3] = group.rate
            self._mirror_tying = (_mirror_permutation(self.fis), rate)
        return self._mirror_tying

    def _update_asn(self, gain: float, dF: Array) -> None:
        """One step ``Δp = rate · gain · ∂F/∂p``, in centre/spread form for triangles."""
        params = self.fis.params
        mirror = self._mirror_tying_arrays()
        if mirror is not None:  # the whole step, then its mirror-symmetric part
            perm, rate = mirror
            step = ((dF.reshape(-1, 3) @ _CENTRE_SPREAD) * (gain * rate)).ravel()
            params += 0.5 * (step - step[perm])
        for group in self._groups:
            if group.triangles:
                P = params[group.slice].reshape(-1, 3)
                if mirror is None:
                    P += (dF[group.slice].reshape(-1, 3) @ _CENTRE_SPREAD) * (gain * group.rate)
                np.minimum(P[:, 0], P[:, 1] - group.min_spread, out=P[:, 0])
                np.maximum(P[:, 2], P[:, 1] + group.min_spread, out=P[:, 2])
            else:
                params[group.slice] += (gain * group.rate) * dF[group.slice]

    def on_episode_end(self, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
        self._reset_trial()

    def predict(self, obs: Any, deterministic: bool = True) -> Array:
        """The ASN's force (``deterministic``) or the SAM's perturbation of it (σ of the last r̂)."""
        x = self.inputs(obs)
        F, _, features = self._asn(x)
        if not deterministic:
            u = self._aen_input(x, features)
            F += self._sigma(self._value(u, self._hidden(u))) * float(self.rng.standard_normal())
        return self._action(F)

    def episode_metrics(self) -> dict[str, float]:
        return self._stats.summary()

    # -- persistence ----------------------------------------------------------------------------
    def _arrays(self) -> dict[str, Array]:
        out = super()._arrays()
        out.update(aen_a=self.aen_a, aen_b=self.aen_b, aen_c=self.aen_c)
        return out

    def _set_arrays(self, arrays: dict[str, Array]) -> None:
        super()._set_arrays(arrays)
        self.aen_a[...] = arrays["aen_a"]
        self.aen_b[...] = arrays["aen_b"]
        self.aen_c[...] = arrays["aen_c"]


class _EpisodeStats:
    """Mean internal reinforcement and SAM σ over an episode (extra metrics columns)."""

    def __init__(self) -> None:
        self.n = 0
        self.r_hat = 0.0
        self.sigma = 0.0

    def add(self, r_hat: float, sigma: float) -> None:
        self.n += 1
        self.r_hat += r_hat
        self.sigma += sigma

    def summary(self) -> dict[str, float]:
        n = max(self.n, 1)
        return {"mean_r_hat": self.r_hat / n, "mean_sigma": self.sigma / n}


@dataclasses.dataclass(frozen=True)
class _Group:
    """A run of parameters updated together: one family block of input or output terms."""

    slice: slice
    rate: Array  #: [n_terms, 1] (triangles) or [n_params]
    triangles: bool
    min_spread: Array  #: [n_terms] (triangles only)


def mirror_map(rulebase: RuleBase) -> dict[tuple[str, str], str]:
    """The mirror label of every label, from the rules' mirror structure [ours].

    The mirror (x, ẋ, θ, θ̇, F) → (−x, −ẋ, −θ, −θ̇, −F) of the cart-pole reflects each variable
    about the centre of its range. A label's mirror must have its peak on the other side of
    that centre (a peak at the centre: a label of the same kind), and the map must carry the
    rule set onto itself: every rule ``if v1 is A and … then F is C`` has the rule
    ``if v1 is m(A) and … then F is m(C)``. The peaks' signs give the candidates (a detuned base
    keeps them); the rules pick the one involution among them. Raises ValueError when there is
    none or more than one. For the 13-rule cart-pole base: NE1 ↔ PO1, ZE1, VS1, NE2 ↔ PO2,
    ZE2, VS2, NE3 ↔ PO3, NE4 ↔ PO4, NS4 ↔ PS4, PL ↔ NL, PM ↔ NM, PS ↔ NS, PVS ↔ NVS, ZE.
    """
    variables = [*rulebase.inputs, *rulebase.outputs]
    per_var: list[list[dict[str, str]]] = []
    for var in variables:
        mid = 0.5 * (var.range[0] + var.range[1])
        tol = 1e-9 * (var.range[1] - var.range[0])
        side = {}
        for term in var.terms:
            if term.shape != "triangle":
                raise ValueError(
                    f"mirror tying needs triangle labels, {var.name}.{term.name} is not"
                )
            d = term.params[1] - mid
            side[term.name] = 0 if abs(d) <= tol else (1 if d > 0 else -1)
        groups = {k: [n for n, sd in side.items() if sd == k] for k in (-1, 0, 1)}
        if len(groups[-1]) != len(groups[1]):
            raise ValueError(f"{var.name}: as many labels must peak below the centre as above")
        maps = []
        for neg in itertools.permutations(groups[-1]):
            for zero in itertools.permutations(groups[0]):
                m = dict(zip(groups[1], neg, strict=True))
                m.update({b: a for a, b in m.items()})
                m.update(dict(zip(groups[0], zero, strict=True)))
                if all(m[m[t]] == t for t in m):
                    maps.append(m)
        per_var.append(maps)
    rules = {_rule_key(rule) for rule in rulebase.rules}
    found = []
    for combo in itertools.product(*per_var):
        m = {v.name: mv for v, mv in zip(variables, combo, strict=True)}
        if all(frozenset((v, m[v][t]) for v, t in key) in rules for key in rules):
            found.append(m)
    if len(found) != 1:
        raise ValueError(f"the rules have {len(found)} mirror maps (mirror tying needs exactly 1)")
    return {(v, t): mt for v, mv in found[0].items() for t, mt in mv.items()}


def _rule_key(rule: Any) -> frozenset[tuple[str, str]]:
    """A rule as the set of its (variable, term) pairs, antecedents and consequents."""
    return frozenset(
        [(a.variable, a.term) for a in rule.antecedents]
        + [(c.variable, c.term) for c in rule.consequents]
    )


def _mirror_permutation(fis: CompiledFIS) -> Array:
    """Index q of the parameter whose negation mirrors each parameter p of ``fis.params``.

    A triangle (a, b, c) mirrors to (−c, −b, −a) of its mirror label (about 0: every range must
    be symmetric about 0, as the cart-pole's are), so the mirror of a step Δ is −Δ[q].
    """
    rb = fis.rulebase
    for var in (*rb.inputs, *rb.outputs):
        if var.range[0] != -var.range[1]:
            raise ValueError(f"mirror tying needs ranges symmetric about 0, {var.name} is not")
    mirror = mirror_map(rb)
    index = {n: i for i, n in enumerate(fis.param_names)}
    perm = np.arange(len(index))
    for (var, term), mterm in mirror.items():
        for p, q in zip("abc", "cba", strict=True):
            perm[index[f"{var}.{term}.{p}"]] = index[f"{var}.{mterm}.{q}"]
    return perm


def _update_groups(fis: CompiledFIS, cfg: GARICConfig) -> list[_Group]:
    """The parameter blocks the ASN learns, with their rates and smallest spreads.

    Rates are per term: ``rate · W_p² / W_F`` with W_p the width of the term's variable and W_F
    that of the output — the step ``Δp̃ = rate · gain · ∂F̃/∂p̃`` taken in coordinates where every
    variable's range has width 1 (p̃ = p / W_p, F̃ = F / W_F) [ours].
    """
    groups = []
    rb = fis.rulebase
    widths = {v.name: float(v.range[1] - v.range[0]) for v in (*rb.inputs, *rb.outputs)}
    w_out = widths[rb.outputs[0].name]
    blocks = [(b, cfg.eta_antecedent, cfg.learn_antecedents) for b in fis.blocks]
    for o in fis.outputs:
        blocks += [(b, cfg.eta, cfg.learn_consequents) for b in o.blocks]
    for block, rate, learn in blocks:
        if not learn or rate == 0.0:
            continue
        width = np.array(
            [widths[n.split(".")[0]] for n in fis.param_names[block.param_slice][:: block.p]]
        )
        triangles = block.family.shape == "triangle"
        rates = rate * width**2 / w_out
        group = _Group(
            block.param_slice,
            rates[:, None] if triangles else np.repeat(rates, block.p),
            triangles,
            cfg.min_spread * width,
        )
        last = groups[-1] if groups else None
        if last and last.triangles and triangles and last.slice.stop == group.slice.start:
            groups[-1] = _Group(  # adjacent triangle blocks are updated as one (speed)
                slice(last.slice.start, group.slice.stop),
                np.concatenate([last.rate, group.rate]),
                True,
                np.concatenate([last.min_spread, group.min_spread]),
            )
        else:
            groups.append(group)
    return groups


class _TriangleLMOMKernel:
    """F and ∂F/∂params of one state for triangle labels, softmin/min and LMOM (see module doc).

    Works on views of the engine's parameter vector, so it sees every in-place update. Unused
    antecedent slots read a sentinel membership of 1000: its softmin weight e^{-1000 k} is 0 and
    ``min`` never picks it, the same numbers as the engine's mask.
    """

    def __init__(self, fis: CompiledFIS):
        block = fis.blocks[0]
        out = fis.outputs[0]
        oblock = out.blocks[0]
        P_in = block.params(fis.params)  # [n_t, 3] views into fis.params
        self.P_out = oblock.params(fis.params)
        self.a, self.b, self.c = P_in[:, 0], P_in[:, 1], P_in[:, 2]
        self.in_slice = block.param_slice
        self.out_slice = oblock.param_slice
        self.vars = fis._block_vars[0]
        self.lo, self.hi = fis.lo[self.vars], fis.hi[self.vars]
        self.n_terms = fis.n_terms
        self.ant_idx = fis.ant_idx
        #: rule weights, None when all are 1
        self.weights = None if (fis.weights == 1.0).all() else fis.weights
        self._mid_half = np.array([[0.5, -0.5], [0.0, 1.0], [0.5, -0.5]])
        self._c1 = np.array([0.5, 0.0, 0.5])  # ∂z/∂(a, b, c) = c1 + w c2
        self._c2 = np.array([-0.5, 1.0, -0.5])
        self.softmin = fis.conjunction == "softmin"
        self.k = fis.softmin_k
        self.ones = np.ones(fis.n_slots)
        self.scatter = fis._scatter  # [R*S, n_t]
        R = fis.n_rules
        self.rows = np.arange(R)
        self.cterm = np.empty(R, dtype=np.intp)  # consequent term (block position) of each rule
        self.cterm[out.rules] = out.cterm
        self.onehot = np.zeros((oblock.n, R))  # term × rule
        self.onehot[self.cterm, self.rows] = 1.0
        self.default = out.default
        self.n_params = fis.params.size
        self._sentinel = np.full(self.n_terms + 1, 1000.0)

    @classmethod
    def build(cls, fis: CompiledFIS) -> _TriangleLMOMKernel | None:
        """The kernel when the rulebase is of the GARIC family, else None (generic path)."""
        if fis.n_outputs != 1 or len(fis.blocks) != 1 or fis.outputs[0].defuzzifier != "lmom":
            return None
        out = fis.outputs[0]
        if len(out.blocks) != 1 or out.linear is not None:
            return None
        if fis.blocks[0].family.shape != "triangle" or out.blocks[0].family.shape != "triangle":
            return None
        if fis.conjunction not in ("softmin", "min") or fis._has_hedges or fis._any_or:
            return None
        for P in (fis.blocks[0].params(fis.params), out.blocks[0].params(fis.params)):
            if not ((P[:, 1] > P[:, 0]).all() and (P[:, 2] > P[:, 1]).all()):
                return None
        return cls(fis)

    def _forward(self, x: Array) -> tuple[Array, ...]:
        """Memberships and rule strengths: (x − a, c − x, 1/(b−a), 1/(c−b), μ, G, e, Σe, w)."""
        x = np.minimum(np.maximum(x[self.vars], self.lo), self.hi)
        xa = x - self.a
        cx = self.c - x
        il = 1.0 / (self.b - self.a)
        ir = 1.0 / (self.c - self.b)
        me = self._sentinel.copy()
        np.maximum(np.minimum(xa * il, cx * ir), 0.0, out=me[:-1])
        G = me[self.ant_idx]  # [R, S]
        if self.softmin:
            e = np.exp(G * -self.k)
            se = e @ self.ones
            w = ((G * e) @ self.ones) / se
        else:
            e = se = None
            w = G.min(axis=1)
        return xa, cx, il, ir, me[:-1], G, e, se, w

    def features(self, x: Array) -> tuple[Array, Array]:
        """Memberships [n_terms] and rule strengths [n_rules] of one state."""
        *_, mu, _, _, _, w_raw = self._forward(x)
        return mu, (w_raw if self.weights is None else w_raw * self.weights)

    def __call__(self, x: Array) -> tuple[float, Array, tuple[Array, Array]]:
        """F, ∂F/∂params and (memberships, strengths) of one state."""
        xa, cx, il, ir, mu, G, e, se, w_raw = self._forward(x)
        w = w_raw if self.weights is None else w_raw * self.weights
        MH = self.P_out[self.cterm] @ self._mid_half  # [R, 2]: ½(a + c), b − ½(a + c)
        half = MH[:, 1]
        z = MH[:, 0] + w * half
        S = w.sum()
        grad = np.zeros(self.n_params)
        if S <= 0.0:
            return self.default, grad, (mu, w)
        F = float(w @ z) / S
        dF_dw = (z - F + w * half) / S
        if self.weights is not None:
            dF_dw *= self.weights
        # consequents: ∂F/∂z_r = w_r/S and ∂z/∂(a, b, c) = (½(1−w), w, ½(1−w))
        k = w / S
        grad[self.out_slice] = (
            (self.onehot @ k)[:, None] * self._c1 + (self.onehot @ (w * k))[:, None] * self._c2
        ).ravel()
        # antecedents: ∂F/∂μ_t = Σ_slots ∂F/∂w_r ∂w_r/∂G_rs, then ∂μ/∂(a, b, c)
        if self.softmin:
            J = e * (1.0 - self.k * (G - w_raw[:, None])) * (dF_dw / se)[:, None]
        else:
            J = np.zeros_like(G)
            J[self.rows, G.argmin(axis=1)] = dF_dw
        g = J.ravel() @ self.scatter
        xb = xa - (self.b - self.a)
        gl = ((xa > 0.0) & (xb < 0.0)) * (g * il * il)
        gr = ((xb >= 0.0) & (cx > 0.0)) * (g * ir * ir)
        dmu = grad[self.in_slice].reshape(-1, 3)
        dmu[:, 0] = gl * xb
        dmu[:, 1] = gr * cx - gl * xa
        dmu[:, 2] = gr * xb
        return F, grad, (mu, w)


def detune(
    rulebase: RuleBase,
    seed: int,
    low: float = 0.02,
    high: float = 0.1,
    jitter: float = 0.3,
    terms: Sequence[str] | None = None,
) -> RuleBase:
    """A copy whose consequent labels are shrunk by factors drawn from the seed [ours].

    The output terms named in ``terms`` (all by default) have their parameters multiplied by
    one common factor ``u ~ U(low, high)`` times a factor of their own
    ``1 + jitter · U(−1, 1)``, so the controller keeps the shape of its rules but pushes too
    weakly (and unevenly) to hold the pole. The draws come from
    ``numpy.random.default_rng([seed, 0xDE7])`` (one a term, named or not): the same seed
    gives the same base.
    """
    rng = np.random.default_rng([int(seed), 0xDE7])
    common = float(rng.uniform(low, high))
    changes: dict[tuple[str, str], tuple[float, ...]] = {}
    for var in rulebase.outputs:
        for term in var.terms:
            factor = common * (1.0 + jitter * float(rng.uniform(-1.0, 1.0)))
            if terms is None or term.name in terms:
                changes[(var.name, term.name)] = tuple(factor * v for v in term.params)
    return rulebase.with_term_params(changes)


def trials_to_success(records: Sequence[Any], horizon: int) -> int | None:
    """Failed trials before the first trial balanced for ``horizon`` steps (None: never).

    ``records`` are the loop's :class:`~fuzzyrl.train.records.EpisodeRecord` s in order; a trial
    succeeds when it lasted ``horizon`` steps without failure (the env truncated it there).
    """
    failures = 0
    for rec in records:
        if not rec.failure and rec.length >= horizon:
            return failures
        if rec.failure:
            failures += 1
    return None
