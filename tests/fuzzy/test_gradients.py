"""Analytic gradients of the compiled engine against central finite differences.

Every differentiable path is covered: each input term family, each conjunction and disjunction,
the hedges, rule weights, and the differentiable defuzzifiers (the grid centroid with min and
product implication and max and sum aggregation, ``wavg``, ``wsum`` and ``lmom``) with the output
term families they take. Inputs and parameters are random and away from kinks (a kink crossing
a grid point between ±eps has probability ~1e-4 per kink): one-sided derivatives at kinks are the
documented behaviour and are not what is tested here.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import (
    Antecedent,
    Consequent,
    Operators,
    Rule,
    RuleBase,
    Term,
    Variable,
)

RTOL = 1e-5
ATOL = 1e-7  # round-off of a central difference: ~1e-16 |y| / EPS with |y| ≲ 10
EPS = 1e-6

INPUT_RANGES = ((0.0, 1.0), (-2.0, 3.0))
INPUT_FAMILIES = ("triangle", "trapezoid", "gaussian", "bell", "sigmoid", "lshoulder", "rshoulder")


def random_term(rng: np.random.Generator, name: str, shape: str, lo: float, hi: float) -> Term:
    """A random, non-degenerate term of ``shape`` on [lo, hi] (kinks off any grid)."""
    span = hi - lo
    centre = lo + span * rng.uniform(0.05, 0.95)
    if shape == "triangle":
        p = (centre - span * rng.uniform(0.2, 0.6), centre, centre + span * rng.uniform(0.2, 0.6))
    elif shape == "trapezoid":
        b, c = centre - span * rng.uniform(0.03, 0.15), centre + span * rng.uniform(0.03, 0.15)
        p = (b - span * rng.uniform(0.2, 0.5), b, c, c + span * rng.uniform(0.2, 0.5))
    elif shape == "gaussian":
        p = (centre, span * rng.uniform(0.15, 0.4))
    elif shape == "bell":
        p = (span * rng.uniform(0.1, 0.3), rng.uniform(1.2, 3.0), centre)
    elif shape == "sigmoid":
        p = (rng.choice([-1.0, 1.0]) * rng.uniform(3.0, 10.0) / span, centre)
    elif shape in ("lshoulder", "rshoulder"):
        p = (centre - span * rng.uniform(0.2, 0.5), centre + span * rng.uniform(0.2, 0.5))
    elif shape in ("constant", "singleton"):
        p = (rng.uniform(lo, hi),)
    elif shape == "linear":
        p = (*rng.uniform(-2.0, 2.0, len(INPUT_RANGES)), rng.uniform(lo, hi))
    else:  # pragma: no cover - a typo in a parametrisation
        raise ValueError(shape)
    return Term(name, shape, tuple(float(v) for v in p))


def make_rulebase(
    seed: int,
    in_shapes: tuple[str, ...],
    out_shapes: tuple[str, ...],
    operators: Operators,
    *,
    connectives: tuple[str, ...] = ("and",),
    hedges: tuple[tuple[str, ...], ...] = ((),),
    weighted: bool = False,
) -> RuleBase:
    """Two inputs with three terms each (shapes cycled) and a full grid of 9 rules.

    Rule k uses connective ``connectives[k % len]``, hedges ``hedges[k % len]`` on its first
    antecedent, a random weight in [0.3, 1] if ``weighted``, and output term ``k % n_out``.
    """
    rng = np.random.default_rng(seed)
    inputs = tuple(
        Variable(
            f"x{i}",
            rng_,
            tuple(
                random_term(rng, f"T{j}", in_shapes[j % len(in_shapes)], *rng_) for j in range(3)
            ),
        )
        for i, rng_ in enumerate(INPUT_RANGES)
    )
    out_range = (-1.0, 4.0)
    out = Variable(
        "y",
        out_range,
        tuple(
            random_term(rng, f"O{j}", out_shapes[j % len(out_shapes)], *out_range) for j in range(4)
        ),
        default=0.5,
    )
    rules = []
    for k, (i, j) in enumerate(itertools.product(range(3), range(3))):
        rules.append(
            Rule(
                (
                    Antecedent("x0", f"T{i}", hedges[k % len(hedges)]),
                    Antecedent("x1", f"T{j}"),
                ),
                (Consequent("y", f"O{k % 4}"),),
                connective=connectives[k % len(connectives)],
                weight=float(rng.uniform(0.3, 1.0)) if weighted else 1.0,
            )
        )
    return RuleBase("grad", inputs, (out,), tuple(rules), operators)


def random_inputs(seed: int, n: int = 5) -> np.ndarray:
    rng = np.random.default_rng(seed + 1000)
    return np.column_stack([rng.uniform(lo + 0.01, hi - 0.01, n) for lo, hi in INPUT_RANGES])


def finite_differences(fis: CompiledFIS, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of the outputs: ∂y/∂params [B, n_out, P] and ∂y/∂x [B, n_out, n_in]."""
    theta = fis.params
    d_params = np.empty((X.shape[0], fis.n_outputs, theta.size))
    for k in range(theta.size):
        keep = theta[k]
        step = EPS * max(1.0, abs(keep))
        theta[k] = keep + step
        up = fis(X)
        theta[k] = keep - step
        down = fis(X)
        theta[k] = keep
        d_params[:, :, k] = (up - down) / (2.0 * step)
    d_inputs = np.empty((X.shape[0], fis.n_outputs, X.shape[1]))
    for i in range(X.shape[1]):
        dx = np.zeros_like(X)
        dx[:, i] = EPS
        d_inputs[:, :, i] = (fis(X + dx) - fis(X - dx)) / (2.0 * EPS)
    return d_params, d_inputs


def assert_gradient_matches(rb: RuleBase, X: np.ndarray) -> None:
    fis = CompiledFIS(rb)
    grad = fis.gradient(X)
    assert grad.fired.all(), "every row should fire a rule (else the test checks zeros)"
    np.testing.assert_allclose(grad.outputs, fis(X), rtol=0, atol=1e-12)
    fd_params, fd_inputs = finite_differences(fis, X)
    # the test must look at non-trivial derivatives
    assert np.abs(grad.d_params).max() > 1e-3
    assert np.abs(grad.d_inputs).max() > 1e-3
    bad = ~np.isclose(grad.d_params, fd_params, rtol=RTOL, atol=ATOL)
    if bad.any():
        b, o, k = np.argwhere(bad)[0]
        raise AssertionError(
            f"d/d {fis.param_names[k]} (row {b}): analytic {grad.d_params[b, o, k]!r}, "
            f"finite differences {fd_params[b, o, k]!r} ({int(bad.sum())} mismatches)"
        )
    np.testing.assert_allclose(grad.d_inputs, fd_inputs, rtol=RTOL, atol=ATOL)


CENTROID = Operators(defuzzifier="centroid", resolution=101)
WAVG = Operators(defuzzifier="wavg")


@pytest.mark.parametrize("family", INPUT_FAMILIES)
@pytest.mark.parametrize(
    ("out_shapes", "operators"),
    [(("constant", "linear"), WAVG), (("triangle",), CENTROID)],
    ids=["tsk", "centroid"],
)
def test_input_term_families(family: str, out_shapes: tuple[str, ...], operators: Operators):
    # a gaussian alongside keeps every row firing whatever the family's support
    rb = make_rulebase(7, (family, family, "gaussian"), out_shapes, operators)
    assert_gradient_matches(rb, random_inputs(7))


@pytest.mark.parametrize("conjunction", ["min", "product", "softmin"])
@pytest.mark.parametrize("disjunction", ["max", "probsum"])
def test_connectives(conjunction: str, disjunction: str):
    ops = Operators(conjunction=conjunction, disjunction=disjunction, defuzzifier="wavg")
    rb = make_rulebase(
        11, ("gaussian", "bell"), ("linear", "constant"), ops, connectives=("and", "or", "and")
    )
    assert_gradient_matches(rb, random_inputs(11))


@pytest.mark.parametrize("softmin_k", [2.0, 10.0, 40.0])
def test_softmin_sharpness(softmin_k: float):
    ops = Operators(conjunction="softmin", softmin_k=softmin_k, defuzzifier="lmom")
    rb = make_rulebase(13, ("gaussian", "triangle", "sigmoid"), ("triangle",), ops)
    assert_gradient_matches(rb, random_inputs(13))


@pytest.mark.parametrize(
    "hedges",
    [
        ("not",),
        ("very",),
        ("somewhat",),
        ("not", "very"),
        ("very", "somewhat"),
        ("somewhat", "not"),
    ],
    ids="-".join,
)
def test_hedges(hedges: tuple[str, ...]):
    ops = Operators(conjunction="product", defuzzifier="wavg")
    rb = make_rulebase(
        17, ("gaussian", "sigmoid", "bell"), ("constant",), ops, hedges=(hedges, (), hedges)
    )
    assert any(r.antecedents[0].hedges == hedges for r in rb.rules)
    assert_gradient_matches(rb, random_inputs(17))


@pytest.mark.parametrize("defuzzifier", ["centroid", "wavg", "lmom"])
def test_rule_weights(defuzzifier: str):
    out = ("constant", "linear") if defuzzifier == "wavg" else ("triangle", "gaussian")
    ops = Operators(defuzzifier=defuzzifier, conjunction="product")
    rb = make_rulebase(19, ("gaussian", "triangle"), out, ops, weighted=True)
    assert len({r.weight for r in rb.rules}) == len(rb.rules)
    assert_gradient_matches(rb, random_inputs(19))


@pytest.mark.parametrize("implication", ["min", "product"])
@pytest.mark.parametrize("aggregation", ["max", "sum"])
@pytest.mark.parametrize(
    "out_shapes",
    [("triangle",), ("trapezoid",), ("gaussian", "bell"), ("lshoulder", "triangle", "rshoulder")],
    ids=["triangle", "trapezoid", "gaussian-bell", "shoulders"],
)
def test_centroid_on_the_grid(implication: str, aggregation: str, out_shapes: tuple[str, ...]):
    ops = Operators(
        conjunction="product",
        implication=implication,
        aggregation=aggregation,
        defuzzifier="centroid",
        resolution=61,
    )
    rb = make_rulebase(23, ("gaussian", "trapezoid", "bell"), out_shapes, ops)
    assert_gradient_matches(rb, random_inputs(23))


@pytest.mark.parametrize(
    ("defuzzifier", "out_shapes"),
    [
        ("wavg", ("constant",)),
        ("wavg", ("linear",)),
        ("wavg", ("singleton", "linear")),
        ("wsum", ("constant", "linear")),
        ("lmom", ("triangle",)),
        ("lmom", ("trapezoid", "gaussian")),
        ("lmom", ("lshoulder", "bell", "rshoulder")),
    ],
)
def test_rule_wise_defuzzifiers(defuzzifier: str, out_shapes: tuple[str, ...]):
    ops = Operators(defuzzifier=defuzzifier, conjunction="min")
    rb = make_rulebase(29, ("triangle", "gaussian", "rshoulder"), out_shapes, ops)
    assert_gradient_matches(rb, random_inputs(29))


def test_piecewise_constant_defuzzifiers_have_no_gradient():
    for defuzzifier in ("bisector", "mom", "som", "lom"):
        rb = make_rulebase(31, ("gaussian",), ("triangle",), Operators(defuzzifier=defuzzifier))
        with pytest.raises(NotImplementedError, match=defuzzifier):
            CompiledFIS(rb).gradient(random_inputs(31))


def test_out_of_range_inputs_have_zero_input_gradient():
    rb = make_rulebase(37, ("gaussian",), ("constant", "linear"), WAVG)
    fis = CompiledFIS(rb)
    X = random_inputs(37, 2)
    X[0, 0] = -5.0  # below x0's range [0, 1]
    X[1, 1] = 9.0  # above x1's range [-2, 3]
    g = fis.gradient(X)
    assert g.d_inputs[0, 0, 0] == 0.0 and g.d_inputs[1, 0, 1] == 0.0
    assert g.d_inputs[0, 0, 1] != 0.0 and g.d_inputs[1, 0, 0] != 0.0
