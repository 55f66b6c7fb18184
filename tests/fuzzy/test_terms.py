"""Membership-function families: values against scikit-fuzzy and worked numbers, family-level
derivatives against finite differences, inverses and α-cut midpoints against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import skfuzzy as fuzz

from fuzzyrl.fuzzy.terms import FAMILIES, inverse, membership

rng = np.random.default_rng(2024)
XS = np.sort(rng.uniform(-3.0, 13.0, 400))  # random, so never exactly on a kink


@pytest.mark.parametrize(
    ("shape", "params", "reference"),
    [
        ("triangle", (1.3, 4.2, 8.9), lambda x: fuzz.trimf(x, [1.3, 4.2, 8.9])),
        ("trapezoid", (0.5, 2.5, 6.0, 11.0), lambda x: fuzz.trapmf(x, [0.5, 2.5, 6.0, 11.0])),
        ("gaussian", (4.0, 1.7), lambda x: fuzz.gaussmf(x, 4.0, 1.7)),
        ("bell", (2.0, 3.5, 5.0), lambda x: fuzz.gbellmf(x, 2.0, 3.5, 5.0)),
        # skfuzzy's sigmf(x, b, c) is 1 / (1 + exp(-c (x - b))): centre b, gain c
        ("sigmoid", (1.5, 6.0), lambda x: fuzz.sigmf(x, 6.0, 1.5)),
        ("sigmoid", (-0.8, 2.0), lambda x: fuzz.sigmf(x, 2.0, -0.8)),
        # a ramp is a trapezoid whose plateau runs off the end of the axis
        ("rshoulder", (2.0, 7.0), lambda x: fuzz.trapmf(x, [2.0, 7.0, 99.0, 100.0])),
        ("lshoulder", (2.0, 7.0), lambda x: fuzz.trapmf(x, [-100.0, -99.0, 2.0, 7.0])),
    ],
)
def test_values_match_scikit_fuzzy(shape, params, reference):
    np.testing.assert_allclose(membership(shape, params, XS), reference(XS), rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("shape", "params", "x", "expected"),
    [
        ("triangle", (0.0, 2.0, 6.0), 1.5, 0.75),
        ("triangle", (0.0, 2.0, 6.0), 5.0, 0.25),
        ("triangle", (0.0, 2.0, 6.0), 6.5, 0.0),
        ("trapezoid", (0.0, 1.0, 3.0, 7.0), 2.0, 1.0),
        ("trapezoid", (0.0, 1.0, 3.0, 7.0), 6.0, 0.25),
        ("gaussian", (1.0, 2.0), 3.0, np.exp(-0.5)),
        ("bell", (2.0, 1.0, 0.0), 2.0, 0.5),
        ("sigmoid", (2.0, 1.0), 1.0, 0.5),
        ("sigmoid", (2.0, 1.0), 1.0 + np.log(3.0) / 2.0, 0.75),
        ("rshoulder", (1.0, 5.0), 2.0, 0.25),
        ("rshoulder", (1.0, 5.0), 9.0, 1.0),
        ("lshoulder", (1.0, 5.0), 2.0, 0.75),
        ("lshoulder", (1.0, 5.0), -9.0, 1.0),
        ("singleton", (2.5,), 2.5, 1.0),
        ("singleton", (2.5,), 2.4, 0.0),
    ],
)
def test_worked_values(shape, params, x, expected):
    assert membership(shape, params, x) == pytest.approx(expected, abs=1e-15)


FAMILY_PARAMS = {
    "triangle": [(1.3, 4.2, 8.9), (-1.0, 3.3, 3.9)],
    "trapezoid": [(0.5, 2.5, 6.0, 11.0), (-2.0, 1.1, 1.7, 4.4)],
    "gaussian": [(4.0, 1.7), (8.0, 0.6)],
    "bell": [(2.0, 3.5, 5.0), (1.0, 1.3, 9.0)],
    "sigmoid": [(1.5, 6.0), (-3.0, 2.0)],
    "rshoulder": [(2.0, 7.0), (-1.0, 0.5)],
    "lshoulder": [(2.0, 7.0), (9.0, 12.5)],
}


@pytest.mark.parametrize("shape", sorted(FAMILY_PARAMS))
def test_family_derivatives_match_finite_differences(shape):
    family = FAMILIES[shape]
    P = np.array(FAMILY_PARAMS[shape], dtype=float)
    x = XS[:, None]
    h = 1e-6
    fd_x = (family.value(x + h, P) - family.value(x - h, P)) / (2 * h)
    np.testing.assert_allclose(family.d_x(x, P), fd_x, rtol=1e-5, atol=1e-7)
    dP = family.d_params(x, P)
    assert dP.shape == (len(XS), len(P), P.shape[1])
    for k in range(P.shape[1]):
        E = np.zeros_like(P)
        E[:, k] = h
        fd = (family.value(x, P + E) - family.value(x, P - E)) / (2 * h)
        np.testing.assert_allclose(dP[..., k], fd, rtol=1e-5, atol=1e-7)
    assert np.abs(dP).max() > 0.05


@pytest.mark.parametrize("w", [0.0, 0.2, 0.5, 0.9, 1.0])
@pytest.mark.parametrize(("c", "s_left", "s_right"), [(2.0, 1.0, 3.0), (-1.0, 2.5, 0.5), (0, 1, 1)])
def test_triangle_cut_mid_is_the_closed_form(w, c, s_left, s_right):
    P = np.array([[c - s_left, c, c + s_right]], dtype=float)
    W = np.array([[w]])
    mid, d_w, d_P = FAMILIES["triangle"].cut_mid(P, W, -10.0, 10.0)
    assert mid[0, 0] == pytest.approx(c + 0.5 * (s_right - s_left) * (1 - w), abs=1e-14)
    assert d_w[0, 0] == pytest.approx(-0.5 * (s_right - s_left), abs=1e-14)
    # ∂/∂(a, b, c) of c_C + ½ (s_R − s_L)(1 − w) with s_L = b − a, s_R = c − b
    np.testing.assert_allclose(d_P[0, 0], [0.5 * (1 - w), w, 0.5 * (1 - w)], atol=1e-14)
    # it is the midpoint of the α-cut given by the inverse of each side
    left = inverse("triangle", P[0], w, side="left")
    right = inverse("triangle", P[0], w, side="right")
    assert mid[0, 0] == pytest.approx(0.5 * (left + right), abs=1e-14)


@pytest.mark.parametrize(
    ("shape", "params", "lo", "hi"),
    [
        ("trapezoid", (0.0, 2.0, 3.0, 7.0), -5.0, 10.0),
        ("rshoulder", (1.0, 4.0), -5.0, 10.0),
        ("lshoulder", (1.0, 4.0), -5.0, 10.0),
        ("gaussian", (2.0, 1.0), -5.0, 10.0),
    ],
)
def test_cut_mid_is_the_midpoint_of_the_alpha_cut(shape, params, lo, hi):
    w = np.array([[0.05, 0.3, 0.77, 0.98]])
    mid, _, _ = FAMILIES[shape].cut_mid(np.array([params], dtype=float), w.T, lo, hi)
    grid = np.linspace(lo, hi, 300_001)
    mu = membership(shape, params, grid)
    for k, level in enumerate(w[0]):
        cut = grid[mu >= level]
        assert mid[k, 0] == pytest.approx(0.5 * (cut[0] + cut[-1]), abs=1e-4)


@pytest.mark.parametrize("w", [0.1, 0.5, 0.93])
@pytest.mark.parametrize(
    ("shape", "params", "side"),
    [
        ("triangle", (1.0, 3.0, 7.0), "left"),
        ("triangle", (1.0, 3.0, 7.0), "right"),
        ("trapezoid", (0.0, 1.0, 4.0, 6.0), "left"),
        ("trapezoid", (0.0, 1.0, 4.0, 6.0), "right"),
        ("rshoulder", (2.0, 5.0), None),
        ("lshoulder", (2.0, 5.0), None),
        ("sigmoid", (1.7, 3.0), None),
        ("sigmoid", (-2.0, 3.0), None),
    ],
)
def test_inverse_undoes_the_membership(w, shape, params, side):
    x = inverse(shape, params, w, side=side)
    assert membership(shape, params, x) == pytest.approx(w, abs=1e-12)


def test_inverse_refuses_what_has_no_inverse():
    with pytest.raises(ValueError, match="side"):
        inverse("triangle", (0, 1, 2), 0.5)
    with pytest.raises(ValueError, match="not monotone"):
        inverse("gaussian", (0, 1), 0.5)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        inverse("rshoulder", (0, 1), 1.5)


@pytest.mark.parametrize(
    ("params", "x", "expected"),
    [
        # a = b: a vertical left edge, a left shoulder on a range that starts at a
        ((0.0, 0.0, 5.0), [0.0, 1.0, 2.5, 5.0, 6.0], [1.0, 0.8, 0.5, 0.0, 0.0]),
        # b = c: a right shoulder
        ((5.0, 10.0, 10.0), [4.0, 5.0, 6.0, 7.5, 10.0], [0.0, 0.0, 0.2, 0.5, 1.0]),
    ],
)
def test_degenerate_triangles_are_shoulders(params, x, expected):
    family = FAMILIES["triangle"]
    P = np.array([params], dtype=float)
    X = np.array(x, dtype=float)[:, None]
    np.testing.assert_allclose(family.value(X, P)[:, 0], expected, atol=1e-15)
    d_x, d_p = family.d_x(X, P), family.d_params(X, P)
    assert np.isfinite(d_x).all() and np.isfinite(d_p).all()
    # on the sloped side the derivative is the slope, ±1/5 here
    sloped = (np.array(expected) > 0) & (np.array(expected) < 1)
    assert sloped.sum() == 2
    np.testing.assert_allclose(np.abs(d_x[sloped, 0]), 0.2, atol=1e-15)
    mid, _, _ = family.cut_mid(P, np.array([[0.4]]), 0.0, 10.0)
    assert np.isfinite(mid).all()
    # the α-cut of the left shoulder (0, 0, 5) at 0.4 is [0, 3]
    if params[0] == params[1]:
        assert mid[0, 0] == pytest.approx(1.5)
