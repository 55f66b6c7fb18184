"""Agreement with the peers: scikit-fuzzy (``skfuzzy.control`` and its defuzzifiers) and simpful.

Three comparisons, each with its own tolerance:

1. **scikit-fuzzy's defuzzifiers on our grid** (min and product implication): the aggregated set is
   rebuilt here from scikit-fuzzy's own membership functions (``trimf``, ``trapmf``, ``gaussmf``)
   sampled on our grid and ``np.fmin``/``np.fmax``/products, then ``skfuzzy.defuzz`` is applied.
   Same set, same integration method (both integrate the piecewise-linear set through the grid
   points): agreement to 1e-9 of the output range.
2. **scikit-fuzzy's ControlSystem** (min implication, max aggregation — all it can do) and
   **simpful's Mamdani inference** (centroid only), at the same resolution. Here the peers differ by
   design, and the tolerance is **one grid step** ``h = (hi - lo) / (resolution - 1)``:
   scikit-fuzzy adds the points where each cut level crosses its term to the universe, so it
   integrates the exactly clipped set while we clip the samples on the grid (the two sets differ
   only inside the grid cells holding a crossing), and it locates the ends of a plateau (som, lom,
   mom) at the crossings where we find the nearest grid point inside: an error below ``h``.
   simpful's centroid is the discrete mean ``Σ m_i y_i / Σ m_i`` over the same grid points and the
   same samples; it differs from our piecewise-linear integral only through the half weights of the
   two end points, by the bound of :func:`end_point_bound` (zero, up to round-off, when the set
   vanishes at both ends of the range).
   The bisector is compared only where it is well conditioned (the aggregated set is ≥ 0.05 there;
   in a gap between two sets any change of area moves it across the gap).
3. **simpful's Sugeno inference** for zero-order TSK (``wavg``, constant consequents): 1e-9.

Documented differences, not compared:

* No rule fired: we return the output's default and report it; scikit-fuzzy raises for centroid
  and bisector (NaN from :func:`skfuzzy_outputs`, checked) and returns the mean/min/max of the
  universe for mom/som/lom; simpful returns 0.
* scikit-fuzzy's centroid divides by ``max(area, machine epsilon)``: sets of area below 1e-9 of the
  range (rules that barely fire, e.g. in a gaussian's tail) are skipped.
* scikit-fuzzy's ``bisector`` takes the cumulative area before a zero segment as 0 (its running
  sum is only stored for non-empty segments): where our bisector falls in the first cell after a
  gap, it is wrong there, and that case is skipped in comparison 1.
* simpful's Sugeno does not weigh the denominator by the rule weight (``Σ w_r v_r z_r / Σ w_r``),
  so TSK rules there have weight 1.
"""

from __future__ import annotations

import numpy as np
import pytest
import skfuzzy as fuzz
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from fuzzyrl import Operators, Rule, RuleBase, Term, Variable, load_rulebase, rulebase_path
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import Antecedent, Consequent
from fuzzyrl.io.skfuzzy_io import (
    simpful_outputs,
    skfuzzy_membership,
    skfuzzy_outputs,
    skfuzzy_simulation,
    to_simpful,
)

PEER_SETTINGS = settings(
    deadline=None,
    max_examples=100,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    derandomize=True,
)


# -- random rulebases ---------------------------------------------------------------------------
@st.composite
def term_params(draw, shape: str, lo: float, hi: float) -> tuple[float, ...]:
    """Ordered, non-degenerate parameters (the feet may lie outside the range)."""
    span = hi - lo
    unit = st.floats(0.0, 1.0)
    if shape == "gaussian":
        return (lo + span * draw(unit), span * (0.05 + 0.4 * draw(unit)))
    n = 3 if shape == "triangle" else 4
    gaps = [0.08 + draw(unit) for _ in range(n - 1)]
    start = lo - 0.2 * span + 1.2 * span * draw(unit)
    scale = span * (0.15 + 0.6 * draw(unit)) / sum(gaps)
    points = [start]
    for g in gaps:
        points.append(points[-1] + g * scale)
    # keep some of the support inside the range
    shift = min(0.0, hi + 0.1 * span - points[-1]) + max(0.0, lo + 0.1 * span - points[-1])
    return tuple(p + shift for p in points)


@st.composite
def variable(draw, name: str, shapes: tuple[str, ...], output: bool = False) -> Variable:
    lo = draw(st.floats(-10.0, 10.0))
    hi = lo + draw(st.floats(1.0, 20.0))
    n = draw(st.integers(2, 4))
    terms = []
    for j in range(n):
        shape = draw(st.sampled_from(shapes))
        terms.append(Term(f"T{j}", shape, draw(term_params(shape, lo, hi))))
    return Variable(name, (lo, hi), tuple(terms), default=0.5 * (lo + hi) if output else None)


@st.composite
def mamdani_rulebase(draw, implications=("min", "product"), defuzzifiers=None) -> RuleBase:
    shapes = ("triangle", "trapezoid", "gaussian")
    n_in = draw(st.integers(1, 3))
    inputs = tuple(draw(variable(f"x{i}", shapes)) for i in range(n_in))
    out = draw(variable("y", shapes, output=True))
    seen = set()
    rules = []
    for _ in range(draw(st.integers(1, 8))):
        used = draw(st.sets(st.integers(0, n_in - 1), min_size=1)) if n_in > 1 else {0}
        ants = tuple(
            Antecedent(f"x{i}", f"T{draw(st.integers(0, len(inputs[i].terms) - 1))}")
            for i in sorted(used)
        )
        if ants in seen:  # distinct antecedent sets: no exact ties between rules by construction
            continue
        seen.add(ants)
        rules.append(
            Rule(
                ants,
                (Consequent("y", f"T{draw(st.integers(0, len(out.terms) - 1))}"),),
                connective=draw(st.sampled_from(["and", "or"])),
                weight=draw(st.sampled_from([1.0, 1.0, 0.8, 0.35])),
            )
        )
    ops = Operators(
        conjunction=draw(st.sampled_from(["min", "product"])),
        disjunction="max",
        implication=draw(st.sampled_from(implications)),
        aggregation="max",
        defuzzifier=draw(
            st.sampled_from(defuzzifiers or ("centroid", "bisector", "mom", "som", "lom"))
        ),
        resolution=draw(st.sampled_from([51, 101, 201])),
    )
    return RuleBase("random", inputs, (out,), tuple(rules), ops)


def inputs_for(rb: RuleBase, seed: int, n: int = 6) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(*v.range, n) for v in rb.inputs])


def grid_step(rb: RuleBase) -> float:
    lo, hi = rb.outputs[0].range
    return (hi - lo) / (rb.operators.resolution - 1)


# -- 1. scikit-fuzzy's defuzzifiers on our grid -------------------------------------------------
def skfuzzy_aggregate(rb: RuleBase, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The aggregated output set of one input row, from scikit-fuzzy's functions on our grid."""
    out = rb.outputs[0]
    grid = np.linspace(*out.range, rb.operators.resolution)
    conj = np.fmin if rb.operators.conjunction == "min" else np.multiply
    agg = np.zeros_like(grid)
    for rule in rb.rules:
        mus = []
        for a in rule.antecedents:
            var = rb.variable(a.variable)
            value = x[rb.input_names.index(a.variable)]
            mus.append(skfuzzy_membership(var.term(a.term), np.array([value]))[0])
        w = conj.reduce(mus) if rule.connective == "and" else np.fmax.reduce(mus)
        w *= rule.weight
        sampled = skfuzzy_membership(out.term(rule.consequents[0].term), grid)
        implied = np.fmin(w, sampled) if rb.operators.implication == "min" else w * sampled
        agg = np.fmax(agg, implied)
    return grid, agg


def area(grid: np.ndarray, m: np.ndarray) -> float:
    """Area of the piecewise-linear set through the samples (np.trapezoid needs numpy 2)."""
    return float(np.sum(0.5 * np.diff(grid) * (m[:-1] + m[1:])))


def maximum_is_a_rounding_tie(m: np.ndarray) -> bool:
    """True where points within rounding (1e-12) of the maximum are not all exactly equal to it.

    scikit-fuzzy's MOM/SOM/LOM take the points equal to the maximum exactly; ours take those
    within 1e-12 of it (a plateau computed along two routes is one plateau), so such sets differ.
    """
    mx = m.max()
    return bool(((m >= mx - 1e-12 * max(mx, 1.0)) != (m == mx)).any())


def maximum_is_split(m: np.ndarray) -> bool:
    """True where the maximum is reached on two or more separate runs of grid points.

    Their mean (MOM) weighs each run by its number of points, which a grid one step finer or
    coarser at a run's edges changes by more than a step when the runs lie far apart
    (scikit-fuzzy's ControlSystem samples its own universe).
    """
    mx = m.max()
    top = (m >= mx - 1e-12 * max(mx, 1.0)).astype(int)
    return int(np.count_nonzero(np.diff(top) == 1) + top[0]) > 1


def skfuzzy_bisector_is_wrong(grid: np.ndarray, m: np.ndarray) -> bool:
    """True where scikit-fuzzy's bisector cell follows a zero cell (see the module docstring)."""
    seg = 0.5 * np.diff(grid) * (m[:-1] + m[1:])
    k = int(np.argmax(np.cumsum(seg) >= 0.5 * seg.sum()))
    return k > 0 and seg[k - 1] == 0.0


@PEER_SETTINGS
@given(rb=mamdani_rulebase(), seed=st.integers(0, 2**16))
def test_grid_defuzzifiers_match_scikit_fuzzy_defuzz(rb: RuleBase, seed: int):
    X = inputs_for(rb, seed)
    ev = CompiledFIS(rb).evaluate(X)
    lo, hi = rb.outputs[0].range
    method = rb.operators.defuzzifier
    for b, x in enumerate(X):
        grid, m = skfuzzy_aggregate(rb, x)
        if m.max() == 0.0:
            assert not ev.fired[b, 0] and ev.outputs[b, 0] == rb.outputs[0].default
            continue
        assert ev.fired[b, 0]
        if area(grid, m) < 1e-9 * (hi - lo):
            continue  # scikit-fuzzy divides by max(area, machine epsilon)
        if method == "bisector" and skfuzzy_bisector_is_wrong(grid, m):
            continue
        if method in ("mom", "som", "lom") and maximum_is_a_rounding_tie(m):
            continue
        expected = fuzz.defuzz(grid, m, method)
        assert ev.outputs[b, 0] == pytest.approx(expected, abs=1e-9 * (hi - lo)), (b, method)


# -- 2. scikit-fuzzy's ControlSystem and simpful's Mamdani --------------------------------------
def one_step(grid: np.ndarray, m: np.ndarray) -> float:
    """scikit-fuzzy's ControlSystem: one grid step (see the module docstring)."""
    return grid[1] - grid[0]


def end_point_bound(grid: np.ndarray, m: np.ndarray) -> float:
    """simpful's discrete mean ``Σ m_i y_i / Σ m_i`` against our piecewise-linear centroid.

    Over the same samples, our centroid is ``(Σ' m_i y_i + h (m_0 - m_N) / 6) / Σ' m_i`` where
    ``Σ'`` halves the weights of the two end points: the two means differ by at most the range
    times the weight moved, ``(m_0 + m_N) / 2``, over ``Σ' m_i``, plus the ``h / 6`` term — and
    agree to round-off when the set vanishes at both ends of the range.
    """
    h, span = grid[1] - grid[0], grid[-1] - grid[0]
    inner = m.sum() - 0.5 * (m[0] + m[-1])
    return (span * 0.5 * (m[0] + m[-1]) + h * abs(m[0] - m[-1]) / 6.0) / inner + 1e-9 * span


def assert_close_to_peer(rb: RuleBase, X: np.ndarray, ours, peer: np.ndarray, tolerance) -> None:
    """``|ours - peer| <= tolerance(grid, aggregated set)`` on every row where a rule fired."""
    lo, hi = rb.outputs[0].range
    for b, x in enumerate(X):
        if not ours.fired[b, 0]:
            continue
        grid, m = skfuzzy_aggregate(rb, x)
        if area(grid, m) < 1e-9 * (hi - lo):
            continue  # scikit-fuzzy divides by max(area, machine epsilon)
        if rb.operators.defuzzifier == "bisector" and np.interp(ours.outputs[b, 0], grid, m) < 0.05:
            continue  # ill-conditioned: see the module docstring
        if rb.operators.defuzzifier == "mom" and maximum_is_split(m):
            continue
        tol = tolerance(grid, m)
        assert abs(ours.outputs[b, 0] - peer[b, 0]) <= tol, (b, ours.outputs[b, 0], peer[b, 0], tol)


@PEER_SETTINGS
@given(rb=mamdani_rulebase(implications=("min",)), seed=st.integers(0, 2**16))
def test_mamdani_matches_scikit_fuzzy_control_system(rb: RuleBase, seed: int):
    X = inputs_for(rb, seed, 4)
    ours = CompiledFIS(rb).evaluate(X)
    peer = skfuzzy_outputs(skfuzzy_simulation(rb, cache=False), X, rb.input_names, ["y"])
    assert_close_to_peer(rb, X, ours, peer, one_step)
    if rb.operators.defuzzifier in ("centroid", "bisector"):
        # scikit-fuzzy has no answer where no rule fired; we have the default
        np.testing.assert_array_equal(np.isnan(peer[:, 0]), ~ours.fired[:, 0])


@PEER_SETTINGS
@given(
    rb=mamdani_rulebase(implications=("min",), defuzzifiers=("centroid",)),
    seed=st.integers(0, 2**16),
)
def test_mamdani_centroid_matches_simpful(rb: RuleBase, seed: int):
    X = inputs_for(rb, seed, 4)
    ours = CompiledFIS(rb).evaluate(X)
    peer = simpful_outputs(to_simpful(rb), rb, X)
    assert_close_to_peer(rb, X, ours, peer, end_point_bound)
    # simpful's answer when no rule fires is 0
    assert (peer[~ours.fired[:, 0], 0] == 0.0).all()


@pytest.mark.parametrize("resolution", [26, 101, 501])
def test_shipped_tipping_matches_both_peers(resolution: int):
    rb = load_rulebase(rulebase_path("tipping"))
    rb = rb.replace(operators=Operators(**{**rb.operators.__dict__, "resolution": resolution}))
    X = np.array([[6.5, 9.8], [0.3, 0.1], [5.0, 5.0], [9.1, 2.2], [3.7, 8.4], [10.0, 0.0]])
    ours = CompiledFIS(rb).evaluate(X)
    assert ours.fired.all()
    sk = skfuzzy_outputs(skfuzzy_simulation(rb), X, rb.input_names, rb.output_names)
    sp = simpful_outputs(to_simpful(rb), rb, X)
    assert_close_to_peer(rb, X, ours, sk, one_step)
    assert_close_to_peer(rb, X, ours, sp, end_point_bound)
    # the discretisation error shrinks with the grid step (it is O(h) or better)
    assert np.abs(ours.outputs - sk).max() <= 0.05 * grid_step(rb)
    if resolution == 26:  # scikit-fuzzy's tutorial: 19.85 for food 6.5, service 9.8
        assert sk[0, 0] == pytest.approx(19.8476, abs=1e-4)


@pytest.mark.parametrize("name", ["cartpole_garic"])
def test_shipped_rulebases_as_mamdani_match_scikit_fuzzy(name: str):
    """Shipped rulebases with Mamdani output terms, evaluated with centroid and min/max."""
    rb = load_rulebase(rulebase_path(name))
    rb = rb.replace(operators=Operators(resolution=201))
    X = inputs_for(rb, 5, 20)
    ours = CompiledFIS(rb).evaluate(X)
    sk = skfuzzy_outputs(skfuzzy_simulation(rb), X, rb.input_names, rb.output_names)
    assert ours.fired.sum() >= 5
    assert_close_to_peer(rb, X, ours, sk, one_step)


# -- 3. zero-order TSK against simpful's Sugeno ---------------------------------------------------
@st.composite
def tsk_rulebase(draw) -> RuleBase:
    rb = draw(mamdani_rulebase(implications=("min",), defuzzifiers=("centroid",)))
    lo, hi = rb.outputs[0].range
    terms = tuple(Term(t.name, "constant", (draw(st.floats(lo, hi)),)) for t in rb.outputs[0].terms)
    rules = tuple(Rule(r.antecedents, r.consequents, r.connective, 1.0) for r in rb.rules)
    return rb.replace(
        outputs=(Variable("y", (lo, hi), terms, default=lo),),
        rules=rules,
        operators=Operators(conjunction=rb.operators.conjunction, defuzzifier="wavg"),
    )


@PEER_SETTINGS
@given(rb=tsk_rulebase(), seed=st.integers(0, 2**16))
def test_zero_order_tsk_matches_simpful_sugeno(rb: RuleBase, seed: int):
    X = inputs_for(rb, seed)
    ours = CompiledFIS(rb).evaluate(X)
    assume(ours.fired.any())
    peer = simpful_outputs(to_simpful(rb), rb, X)
    lo, hi = rb.outputs[0].range
    fired = ours.fired[:, 0]
    np.testing.assert_allclose(ours.outputs[fired, 0], peer[fired, 0], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(ours.outputs[~fired, 0], lo)  # our default; simpful says 0


@pytest.mark.parametrize("name", ["power_control_actor", "fql_cartpole"])
def test_shipped_tsk_rulebases_match_simpful_sugeno(name: str):
    rb = load_rulebase(rulebase_path(name))
    assert rb.operators.defuzzifier == "wavg"
    X = inputs_for(rb, 3, 25)
    ours = CompiledFIS(rb).evaluate(X)
    assert ours.fired.all()
    peer = simpful_outputs(to_simpful(rb), rb, X)
    np.testing.assert_allclose(ours.outputs, peer, rtol=0, atol=1e-9)
