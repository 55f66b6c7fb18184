"""The engine's triangle/LMOM fast path equals its general path, and is chosen where it applies."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.fuzzy.compiled import CompiledFIS

TOL = 1e-10


@pytest.fixture(scope="module")
def base():
    return load_rulebase(rulebase_path("cartpole_garic"))


def _with(rb, **operators):
    return rb.replace(operators=dataclasses.replace(rb.operators, **operators))


def _states(n: int, rng: np.random.Generator) -> np.ndarray:
    X = rng.uniform([-0.3, -2.5, -2.6, -3.5], [0.3, 2.5, 2.6, 3.5], (n, 4))  # some out of range
    X[: n // 3, :2] *= 0.05  # near upright, where the VS rules fire
    X[-5:] = [0.0, 0.0, 0.0, 0.0]  # at label peaks and feet
    return X


def _general(fis: CompiledFIS) -> CompiledFIS:
    """The same compiled rulebase with its fast path switched off."""
    twin = CompiledFIS(fis.rulebase)
    twin._triangle_lmom = None
    return twin


def _assert_same(fast, slow) -> None:
    for name in ("outputs", "strengths", "memberships", "d_params", "d_inputs"):
        if hasattr(slow, name):
            np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), atol=TOL)
    np.testing.assert_array_equal(fast.fired, slow.fired)


@pytest.mark.parametrize("conjunction", ["softmin", "min"])
def test_fast_path_equals_the_general_path(base, conjunction) -> None:
    rb = _with(base, conjunction=conjunction)
    weighted = tuple(
        dataclasses.replace(r, weight=0.5) if i % 3 == 0 else r for i, r in enumerate(rb.rules)
    )
    for rules in (rb.rules, weighted):  # rule weights 1, and some of 0.5
        fis = CompiledFIS(rb.replace(rules=rules))
        assert fis._triangle_lmom is not None
        slow = _general(fis)
        rng = np.random.default_rng(0)
        X = _states(200, rng)
        P = fis.params + rng.uniform(0.0, 0.02, (len(X), fis.params.size))  # feet move apart
        for params in (None, P):  # shared parameters; one row a state (a population)
            _assert_same(fis.gradient(X, params=params), slow.gradient(X, params=params))
            _assert_same(fis.evaluate(X, params=params), slow.evaluate(X, params=params))
            for got, want in zip(fis.features(X, params), slow.features(X, params), strict=True):
                np.testing.assert_allclose(got, want, atol=TOL)
            np.testing.assert_allclose(fis(X, params=params), slow(X, params=params), atol=TOL)
        for x, p in zip(X[:40], P[:40], strict=True):  # one state, with its own parameters
            for params in (None, p, p[None]):
                _assert_same(fis.gradient(x, params=params), slow.gradient(x, params=params))
                _assert_same(fis.evaluate(x, params=params), slow.evaluate(x, params=params))
                np.testing.assert_allclose(fis(x, params=params), slow(x, params=params), atol=TOL)
        fis.params[1::3] += 0.001  # in-place updates are seen
        slow.params[:] = fis.params
        _assert_same(fis.gradient(X), slow.gradient(X))


def test_no_rule_fired_gives_the_default_and_zero_gradients(base) -> None:
    fis = CompiledFIS(base)
    P = np.tile(fis.params, (2, 1))
    for var in base.inputs:  # no label covers the state: every rule's strength is 0
        for term in var.terms:
            P[1, fis.param_index(var.name, term.name)] = [10.0, 11.0, 12.0]
    X = np.zeros((2, 4))
    g = fis.gradient(X, params=P)
    assert g.fired.tolist() == [[True], [False]]
    assert g.outputs[1, 0] == fis.outputs[0].default
    assert not g.d_params[1].any() and not g.d_inputs[1].any() and g.d_params[0].any()
    _assert_same(g, _general(fis).gradient(X, params=P))


def test_fast_path_is_chosen_only_where_it_applies(base) -> None:
    for rb in (_with(base, conjunction="product"), _with(base, defuzzifier="centroid")):
        assert CompiledFIS(rb)._triangle_lmom is None
    fis = CompiledFIS(base)
    assert fis._triangle_lmom is not None
    # a label with a zero spread (a = b): the general path computes that call
    P = fis.params.copy()
    sl = fis.param_index("theta", "PO1")
    P[sl.start + 1] = P[sl.start]
    x = np.array([0.05, 0.1, 0.1, -0.2])
    slow = _general(fis)
    _assert_same(fis.gradient(x, params=P), slow.gradient(x, params=P))
    assert np.isfinite(fis.gradient(x, params=P).d_params).all()
