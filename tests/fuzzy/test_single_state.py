"""The single-state path (one state [n_inputs], one parameter vector) gives the batch path's
numbers and keeps its error behaviour, on every shipped rulebase and on random ones."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl import InputError, load_rulebase, rulebase_path
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import Antecedent, Consequent, Operators, Rule, RuleBase, Variable
from tests.fuzzy.test_gradients import INPUT_FAMILIES, INPUT_RANGES, random_term

SHIPPED = [
    "cartpole_garic",
    "cartpole_garic_5label",
    "cartpole_garic_angle9",
    "fql_cartpole",
    "fql_mountaincar",
    "power_control_actor",
    "power_control_actor_tuned",
    "sensor_allocation",
    "sensor_motion",
    "tileworld_independent",
    "tileworld_perception",
    "tipping",
]

#: (defuzzifier, output families, conjunction, implication, aggregation)
KINDS = [
    ("centroid", ("triangle", "trapezoid", "gaussian"), "min", "min", "max"),
    ("centroid", ("triangle", "rshoulder"), "product", "product", "sum"),
    ("bisector", ("triangle", "gaussian"), "min", "min", "sum"),
    ("mom", ("trapezoid", "triangle"), "product", "min", "max"),
    ("wavg", ("constant", "singleton"), "min", "min", "max"),
    ("wavg", ("constant", "linear", "singleton"), "product", "min", "max"),
    ("wsum", ("constant",), "softmin", "min", "max"),
    ("lmom", ("triangle", "sigmoid", "lshoulder"), "softmin", "min", "max"),
    ("lmom", ("trapezoid", "gaussian"), "min", "min", "max"),
]


def random_rulebase(seed: int, kind: tuple) -> RuleBase:
    """Two inputs of 2-4 terms of random families; rules with random hedges, connectives and
    weights; some rules leave an input out; two outputs, one of them with a gap of no rules."""
    defuzzifier, out_shapes, conjunction, implication, aggregation = kind
    rng = np.random.default_rng(seed)
    inputs = []
    for i, rng_ in enumerate(INPUT_RANGES):
        shapes = [str(s) for s in rng.choice(INPUT_FAMILIES, size=rng.integers(2, 5))]
        terms = tuple(random_term(rng, f"T{j}", s, *rng_) for j, s in enumerate(shapes))
        inputs.append(Variable(f"x{i}", rng_, terms))
    outputs = tuple(
        Variable(
            name,
            (-1.0, 4.0),
            tuple(
                random_term(rng, f"O{j}", out_shapes[j % len(out_shapes)], -1.0, 4.0)
                for j in range(3)
            ),
            default=0.25,
        )
        for name in ("y", "z")
    )
    rules = []
    for _ in range(rng.integers(3, 12)):
        ants = []
        for var in inputs if rng.uniform() < 0.8 else inputs[: rng.integers(1, 3)]:
            hedges = [(), (), ("very",), ("somewhat",), ("not",), ("not", "very")]
            ants.append(
                Antecedent(
                    var.name,
                    var.terms[rng.integers(len(var.terms))].name,
                    hedges[rng.integers(len(hedges))],
                )
            )
        cons = [Consequent("y", f"O{rng.integers(3)}")]
        if rng.uniform() < 0.5:
            cons.append(Consequent("z", f"O{rng.integers(3)}"))
        rules.append(
            Rule(
                tuple(ants),
                tuple(cons),
                connective="or" if rng.uniform() < 0.2 else "and",
                weight=float(rng.choice([1.0, 1.0, 0.6])),
            )
        )
    ops = Operators(
        conjunction=conjunction,
        implication=implication,
        aggregation=aggregation,
        defuzzifier=defuzzifier,
        resolution=101,
    )
    return RuleBase("single", tuple(inputs), outputs, tuple(rules), ops)


def states(rb: RuleBase, seed: int, n: int = 40) -> np.ndarray:
    """States inside the ranges, on their edges and outside them (clipped)."""
    rng = np.random.default_rng(seed)
    lo = np.array([v.range[0] for v in rb.inputs])
    hi = np.array([v.range[1] for v in rb.inputs])
    X = rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), (n, len(lo)))
    X[:3] = [lo, hi, 0.5 * (lo + hi)]
    return X


def assert_single_matches_batch(fis, X: np.ndarray, params=None) -> None:
    batch = fis.evaluate(X, params=params)
    for b, x in enumerate(X):
        one = fis.evaluate(x, params=params)
        # memberships and strengths: the same elementwise operations, bit for bit
        np.testing.assert_array_equal(one.memberships[0], batch.memberships[b])
        np.testing.assert_array_equal(one.strengths[0], batch.strengths[b])
        np.testing.assert_array_equal(fis.strengths(x, params=params), batch.strengths[b])
        # outputs: sums in another order (a dot product instead of a matrix product)
        np.testing.assert_allclose(one.outputs[0], batch.outputs[b], rtol=1e-13, atol=1e-13)
        np.testing.assert_array_equal(one.fired[0], batch.fired[b])
        np.testing.assert_array_equal(fis(x, params=params), one.outputs[0])
        assert one.outputs.shape == (1, fis.n_outputs) and one.strengths.shape == (1, fis.n_rules)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_rulebases_single_state_equals_batch(name):
    fis = CompiledFIS(load_rulebase(rulebase_path(name)))
    assert_single_matches_batch(fis, states(fis.rulebase, 0))


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: "-".join(map(str, k[:1] + k[2:])))
@pytest.mark.parametrize("seed", range(12))
def test_random_rulebases_single_state_equals_batch(kind, seed):
    fis = CompiledFIS(random_rulebase(seed, kind))
    X = states(fis.rulebase, seed)
    ev = fis.evaluate(X)
    assert ev.fired[:, 0].any()  # the comparison sees real outputs
    assert_single_matches_batch(fis, X)


def test_single_state_with_params_override():
    fis = CompiledFIS(random_rulebase(4, KINDS[5]))
    X = states(fis.rulebase, 4, 10)
    theta = fis.params + np.random.default_rng(0).normal(0.0, 0.02, fis.params.size)
    assert not np.allclose(fis(X, params=theta), fis(X))
    assert_single_matches_batch(fis, X, params=theta)
    # a population of one row with one state: the batch path, the same numbers
    for x in X:
        np.testing.assert_allclose(
            fis(x, params=theta[None]), fis(x, params=theta), rtol=1e-13, atol=1e-13
        )


def test_single_state_sees_params_updated_in_place():
    fis = CompiledFIS(load_rulebase(rulebase_path("fql_cartpole")))
    x = np.array([0.01, -0.2, 0.03, 0.1])
    before = fis.evaluate(x)
    fis.params[fis.param_names.index("x.N.c")] = 1.0  # an input term
    fis.params[-1] += 0.5  # a consequent
    after = fis.evaluate(x)
    assert not np.allclose(before.memberships, after.memberships)
    assert not np.allclose(before.outputs, after.outputs)
    np.testing.assert_allclose(after.outputs, fis(x[None]), rtol=1e-13)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_single_state_non_finite_input_names_the_variable(bad):
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    for call in (fis, fis.evaluate, fis.strengths):
        with pytest.raises(InputError, match=r"input 'service' is .* in row 0"):
            call(np.array([3.0, bad]))


def test_single_state_large_finite_inputs_are_clipped_not_rejected():
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    # their sum overflows to inf: the slow check finds them finite and they are clipped
    np.testing.assert_array_equal(fis(np.array([1e308, 1e308])), fis(np.array([10.0, 10.0])))


def test_single_state_wrong_shape_raises():
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    with pytest.raises(InputError, match=r"\[B, 2\]"):
        fis(np.array([1.0, 2.0, 3.0]))


@pytest.mark.parametrize("defuzzifier", ["wavg", "wsum", "centroid", "lmom"])
def test_single_state_no_rule_fired_gives_the_default(defuzzifier):
    from tests.fuzzy.test_compiled import _gap_rulebase

    fis = CompiledFIS(_gap_rulebase(defuzzifier, 0.25))
    ev = fis.evaluate(np.array([5.0]))
    assert not ev.fired[0, 0] and ev.no_rule_fired == 1
    assert ev.outputs[0, 0] == 0.25 == fis(np.array([5.0]))[0]
    assert fis.evaluate(np.array([9.0])).fired[0, 0]
