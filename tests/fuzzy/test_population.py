"""A population of parameter vectors, one a row, evaluates as each row would alone."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import Antecedent, Consequent, Operators, Rule, RuleBase, Term, Variable


def _rulebase(defuzzifier: str, implication: str = "min", aggregation: str = "max") -> RuleBase:
    tri = lambda n, a, b, c: Term(n, "triangle", (a, b, c))  # noqa: E731
    inputs = (
        Variable("u", (0.0, 10.0), (tri("lo", -2, 0, 6), tri("hi", 4, 10, 12))),
        Variable("v", (-1.0, 1.0), (Term("neg", "gaussian", (-1.0, 0.6)), tri("pos", -0.5, 1, 2))),
    )
    if defuzzifier in ("wavg", "wsum"):
        terms = (
            Term("a", "constant", (1.5,)),
            Term("b", "linear", (0.3, -2.0, 0.7)),
            Term("c", "singleton", (4.0,)),
        )
    else:
        terms = (tri("a", -5, -2, 1), tri("b", -1, 1.5, 3), Term("c", "trapezoid", (1, 3, 4, 5)))
    outputs = (Variable("y", (-5.0, 5.0), terms, default=0.0),)
    rules = (
        Rule((Antecedent("u", "lo"), Antecedent("v", "neg")), (Consequent("y", "a"),)),
        Rule((Antecedent("u", "hi"), Antecedent("v", "neg")), (Consequent("y", "b"),)),
        Rule((Antecedent("u", "lo"), Antecedent("v", "pos")), (Consequent("y", "c"),)),
        Rule((Antecedent("u", "hi"), Antecedent("v", "pos")), (Consequent("y", "b"),), weight=0.7),
    )
    conj = "softmin" if defuzzifier == "lmom" else "product"
    ops = Operators(
        conjunction=conj,
        implication=implication,
        aggregation=aggregation,
        defuzzifier=defuzzifier,
        resolution=201,
    )
    return RuleBase("pop", inputs, outputs, rules, ops)


CASES = [
    ("centroid", "min", "max"),
    ("centroid", "product", "sum"),
    ("centroid", "min", "sum"),
    ("bisector", "min", "max"),
    ("mom", "product", "max"),
    ("wavg", "min", "max"),
    ("wsum", "min", "max"),
    ("lmom", "min", "max"),
]


@pytest.mark.parametrize(("defuzzifier", "implication", "aggregation"), CASES)
def test_population_rows_match_individual_evaluations(defuzzifier, implication, aggregation):
    fis = CompiledFIS(_rulebase(defuzzifier, implication, aggregation))
    rng = np.random.default_rng(3)
    B = 7
    X = np.column_stack([rng.uniform(0, 10, B), rng.uniform(-1, 1, B)])
    # perturb every parameter a little, differently in each row (orders stay valid)
    theta = fis.params + rng.normal(0.0, 0.05, (B, fis.params.size))
    together = fis.evaluate(X, params=theta)
    for b in range(B):
        alone = fis.evaluate(X[b : b + 1], params=theta[b])
        np.testing.assert_allclose(together.outputs[b], alone.outputs[0], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(together.strengths[b], alone.strengths[0], rtol=1e-12)
    # and the population really used its own rows: not the shared parameters
    assert not np.allclose(together.outputs, fis.evaluate(X).outputs)


@pytest.mark.parametrize(
    ("defuzzifier", "implication", "aggregation"),
    [c for c in CASES if c[0] in ("centroid", "wavg", "wsum", "lmom")],
)
def test_population_gradients_match_individual_gradients(defuzzifier, implication, aggregation):
    fis = CompiledFIS(_rulebase(defuzzifier, implication, aggregation))
    rng = np.random.default_rng(5)
    B = 5
    X = np.column_stack([rng.uniform(0, 10, B), rng.uniform(-1, 1, B)])
    theta = fis.params + rng.normal(0.0, 0.05, (B, fis.params.size))
    together = fis.gradient(X, params=theta)
    for b in range(B):
        alone = fis.gradient(X[b : b + 1], params=theta[b])
        np.testing.assert_allclose(together.d_params[b], alone.d_params[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(together.d_inputs[b], alone.d_inputs[0], rtol=1e-10, atol=1e-12)


def test_population_params_of_the_wrong_shape_are_refused():
    from fuzzyrl.errors import InputError

    fis = CompiledFIS(_rulebase("centroid"))
    with pytest.raises(InputError, match="params must be"):
        fis.evaluate(np.zeros((3, 2)), params=np.zeros((2, fis.params.size)))
