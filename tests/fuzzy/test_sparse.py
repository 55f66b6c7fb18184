"""The sparse path (only the rules that can fire a row) gives the dense path's numbers, and falls
back on it where it does not apply."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import Antecedent, Consequent, Operators, Rule, RuleBase, Term, Variable
from fuzzyrl.fuzzy.sparse import SparseStrengths


def input_terms(n: int, shape: str, overlap: float) -> tuple[Term, ...]:
    """n terms on [0, 1] peaking at evenly spaced points; ``overlap`` 1 is a strong partition
    (feet at the neighbours' peaks), more makes each point lie in more terms."""
    peaks = np.linspace(0.0, 1.0, n)
    h = (peaks[1] - peaks[0]) * overlap
    terms = []
    for k, p in enumerate(peaks):
        if shape == "gaussian":
            terms.append(Term(f"T{k}", "gaussian", (float(p), float(h / 2))))
        elif shape == "mixed" and k == 0:
            terms.append(Term(f"T{k}", "lshoulder", (float(p), float(p + h))))
        elif shape == "mixed" and k == n - 1:
            terms.append(Term(f"T{k}", "rshoulder", (float(p - h), float(p))))
        elif shape == "mixed" and k % 2:
            q = 0.2 * h
            terms.append(Term(f"T{k}", "trapezoid", (p - h + q, p - q, p + q, p + h - q)))
        else:
            terms.append(Term(f"T{k}", "triangle", (float(p - h), float(p), float(p + h))))
    return tuple(terms)


def grid_rulebase(
    n_in: int,
    n_terms: int,
    defuzzifier: str = "centroid",
    *,
    shape: str = "triangle",
    overlap: float = 1.0,
    conjunction: str = "min",
    implication: str = "min",
    aggregation: str = "max",
    weighted: bool = False,
    drop: float = 0.0,
    two_outputs: bool = False,
    seed: int = 0,
) -> RuleBase:
    """A full grid of rules (or a random part of it, ``drop``), in shuffled order with shuffled
    antecedents; a second output ``z`` takes a consequent from half of the rules."""
    rng = np.random.default_rng(seed)
    inputs = tuple(
        Variable(f"x{i}", (0.0, 1.0), input_terms(n_terms, shape, overlap)) for i in range(n_in)
    )
    if defuzzifier in ("wavg", "wsum"):
        out_terms = tuple(Term(f"O{k}", "constant", (float(rng.uniform(-1, 2)),)) for k in range(5))
    else:
        out_terms = tuple(
            Term(f"O{k}", t.shape, t.params) for k, t in enumerate(input_terms(5, "triangle", 1.0))
        )
    outputs = [Variable("y", (0.0, 1.0), out_terms, default=0.5)]
    if two_outputs:
        outputs.append(Variable("z", (0.0, 1.0), out_terms, default=0.25))
    combos = list(itertools.product(range(n_terms), repeat=n_in))
    rng.shuffle(combos)
    rules = []
    for combo in combos[: int(round(len(combos) * (1.0 - drop)))]:
        ants = [Antecedent(f"x{i}", f"T{k}") for i, k in enumerate(combo)]
        rng.shuffle(ants)
        cons = [Consequent("y", f"O{int(rng.integers(5))}")]
        if two_outputs and rng.uniform() < 0.5:
            cons.append(Consequent("z", f"O{int(rng.integers(5))}"))
        weight = float(rng.choice([1.0, 0.7, 0.3])) if weighted else 1.0
        rules.append(Rule(tuple(ants), tuple(cons), weight=weight))
    ops = Operators(
        conjunction=conjunction,
        implication=implication,
        aggregation=aggregation,
        defuzzifier=defuzzifier,
        resolution=101,
    )
    return RuleBase("grid", inputs, tuple(outputs), tuple(rules), ops)


def rows(n_in: int, n_terms: int, seed: int, n: int = 150) -> np.ndarray:
    """Random rows, with some inputs exactly on a peak (one nonzero term), on the range's
    edges and outside it (clipped)."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(-0.1, 1.1, (n, n_in))
    peaks = np.linspace(0.0, 1.0, n_terms)
    on_peak = rng.uniform(size=X.shape) < 0.2
    X[on_peak] = rng.choice(peaks, size=int(on_peak.sum()))
    return X


def dense_twin(rb: RuleBase) -> CompiledFIS:
    fis = CompiledFIS(rb)
    fis._sparse = None
    return fis


def assert_sparse_equals_dense(rb: RuleBase, X: np.ndarray, *, sparse: bool = True) -> None:
    fis, dense = CompiledFIS(rb), dense_twin(rb)
    got, want = fis.evaluate(X), dense.evaluate(X)
    assert isinstance(got.rule_strengths, SparseStrengths) == sparse
    assert isinstance(want.rule_strengths, np.ndarray)
    np.testing.assert_allclose(got.outputs, want.outputs, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(got.fired, want.fired)
    np.testing.assert_allclose(got.strengths, want.strengths, rtol=1e-15, atol=0)
    np.testing.assert_allclose(fis.strengths(X), want.strengths, rtol=1e-15, atol=0)
    np.testing.assert_allclose(fis(X), want.outputs, rtol=0, atol=1e-12)
    assert np.ptp(want.outputs[want.fired]) > 0.05  # the comparison sees varied outputs


CASES = {
    "centroid-min-max": dict(defuzzifier="centroid"),
    "centroid-product-sum": dict(
        defuzzifier="centroid", conjunction="product", implication="product", aggregation="sum"
    ),
    "bisector-product-max": dict(defuzzifier="bisector", implication="product"),
    "mom": dict(defuzzifier="mom"),
    "lom-weighted": dict(defuzzifier="lom", weighted=True),
    "wavg-min": dict(defuzzifier="wavg"),
    "wavg-product-weighted": dict(defuzzifier="wavg", conjunction="product", weighted=True),
    "wsum": dict(defuzzifier="wsum", conjunction="product"),
    "centroid-mixed-families": dict(defuzzifier="centroid", shape="mixed"),
    "wavg-mixed-families": dict(defuzzifier="wavg", shape="mixed"),
    "centroid-incomplete-grid": dict(defuzzifier="centroid", drop=0.3),
    "wavg-incomplete-grid": dict(defuzzifier="wavg", drop=0.3),
    "centroid-two-outputs": dict(defuzzifier="centroid", two_outputs=True),
    "wavg-two-outputs": dict(defuzzifier="wavg", two_outputs=True, weighted=True),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("seed", range(3))
def test_sparse_equals_dense_on_strong_partitions(case, seed):
    rb = grid_rulebase(4, 5, seed=seed, **CASES[case])
    assert_sparse_equals_dense(rb, rows(4, 5, seed))


@pytest.mark.parametrize("defuzzifier", ["centroid", "wavg"])
def test_sparse_equals_dense_when_more_than_two_terms_fire(defuzzifier):
    # wide triangles: three terms an input at most points, 3^5 = 243 of 7776 rules a row
    rb = grid_rulebase(5, 6, defuzzifier, overlap=1.4, conjunction="product")
    X = rows(5, 6, 1, 60)
    plan = CompiledFIS(rb)._sparse
    M = CompiledFIS(rb).memberships(np.clip(X, 0, 1))
    assert plan.strengths(M).rules.shape[1] == 3**5
    assert_sparse_equals_dense(rb, X)


def test_gaussian_terms_take_the_dense_path():
    # every term is nonzero everywhere: all rules fire, the sparse path declines
    rb = grid_rulebase(4, 5, "centroid", shape="gaussian")
    assert CompiledFIS(rb)._sparse is not None
    assert_sparse_equals_dense(rb, rows(4, 5, 2), sparse=False)


def test_small_batches_take_the_dense_path():
    rb = grid_rulebase(4, 5, "wavg")
    assert_sparse_equals_dense(rb, rows(4, 5, 3, 4), sparse=False)


@pytest.mark.parametrize(
    "change",
    ["hedge", "or", "softmin", "missing input", "same antecedents"],
)
def test_rulebases_that_are_not_lookup_tables_have_no_sparse_plan(change):
    rb = grid_rulebase(4, 4, "wavg")
    rules = list(rb.rules)
    first = rules[0]
    if change == "hedge":
        a = first.antecedents
        hedged = Antecedent(a[0].variable, a[0].term, ("very",))
        rules[0] = Rule((hedged, *a[1:]), first.consequents)
    elif change == "or":
        rules[0] = Rule(first.antecedents, first.consequents, connective="or")
    elif change == "missing input":
        rules[0] = Rule(first.antecedents[1:], first.consequents)
    elif change == "same antecedents":
        rules[1] = Rule(first.antecedents, rules[1].consequents)
    ops = Operators(conjunction="softmin" if change == "softmin" else "min", defuzzifier="wavg")
    rb = rb.replace(rules=tuple(rules), operators=ops)
    assert CompiledFIS(rb)._sparse is None
    assert_sparse_equals_dense(rb, rows(4, 4, 4), sparse=False)


def test_population_params_take_the_dense_path():
    rb = grid_rulebase(4, 5, "centroid")
    fis = CompiledFIS(rb)
    X = rows(4, 5, 5, 40)
    theta = np.tile(fis.params, (len(X), 1))
    theta[:, -3:] += 0.01  # a consequent term moves
    ev = fis.evaluate(X, params=theta)
    assert isinstance(ev.rule_strengths, np.ndarray)
    np.testing.assert_allclose(
        ev.outputs, dense_twin(rb).evaluate(X, params=theta).outputs, rtol=0, atol=1e-12
    )


@pytest.mark.parametrize("defuzzifier", ["centroid", "wavg"])
def test_gradients_stay_dense_and_agree_with_sparse_outputs(defuzzifier):
    rb = grid_rulebase(4, 4, defuzzifier, conjunction="product")
    fis = CompiledFIS(rb)
    X = rows(4, 4, 6, 70)
    sparse_outputs = fis.evaluate(X)
    assert isinstance(sparse_outputs.rule_strengths, SparseStrengths)
    g = fis.gradient(X)
    np.testing.assert_allclose(g.outputs, sparse_outputs.outputs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(g.strengths, sparse_outputs.strengths, rtol=1e-15, atol=0)
    dense = dense_twin(rb).gradient(X)
    np.testing.assert_array_equal(g.d_params, dense.d_params)


def test_dense_strengths_are_made_once_on_demand():
    rb = grid_rulebase(4, 5, "wavg")
    ev = CompiledFIS(rb).evaluate(rows(4, 5, 7))
    candidates = ev.rule_strengths
    assert candidates.rules.shape == candidates.values.shape == (150, 16)
    first = ev.strengths
    assert ev.strengths is first and first.shape == (150, 625)
    assert (np.count_nonzero(first, axis=1) <= 16).all()
