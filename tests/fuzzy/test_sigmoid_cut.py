"""LMOM of a sigmoid consequent: the α-cut midpoint, against a fine grid and finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.fuzzy.terms import FAMILIES

LO, HI = -2.0, 2.0


@pytest.mark.parametrize("params", [(3.0, 0.5), (-2.0, -0.3)])
def test_sigmoid_cut_midpoint_matches_a_fine_grid(params):
    P = np.array([params])
    w = np.array([[0.3], [0.7], [0.05]])
    mid, _, _ = FAMILIES["sigmoid"].cut_mid(P, w, LO, HI)
    ys = np.linspace(LO, HI, 400_001)
    mu = FAMILIES["sigmoid"].value(ys[:, None], P)[:, 0]
    for i, wi in enumerate(w[:, 0]):
        cut = ys[mu >= wi]
        assert mid[i, 0] == pytest.approx(0.5 * (cut.min() + cut.max()), abs=2e-5)


@pytest.mark.parametrize("params", [(3.0, 0.5), (-2.0, -0.3)])
def test_sigmoid_cut_midpoint_derivatives_match_finite_differences(params):
    fam = FAMILIES["sigmoid"]
    P = np.array([params])
    w = np.array([[0.3], [0.7], [0.05]])
    mid, d_w, d_P = fam.cut_mid(P, w, LO, HI)
    eps = 1e-6
    up, _, _ = fam.cut_mid(P, w + eps, LO, HI)
    dn, _, _ = fam.cut_mid(P, w - eps, LO, HI)
    np.testing.assert_allclose(d_w, (up - dn) / (2 * eps), rtol=1e-5)
    for k in range(2):
        Pu, Pd = P.copy(), P.copy()
        Pu[0, k] += eps
        Pd[0, k] -= eps
        num = (fam.cut_mid(Pu, w, LO, HI)[0] - fam.cut_mid(Pd, w, LO, HI)[0]) / (2 * eps)
        np.testing.assert_allclose(d_P[..., k], num, rtol=1e-5, atol=1e-9)


def test_sigmoid_cut_edge_outside_the_range_is_clipped_without_nan():
    P = np.array([[3.0, 0.5]])
    w = np.array([[0.0], [1.0], [1e-12]])
    mid, d_w, d_P = FAMILIES["sigmoid"].cut_mid(P, w, LO, HI)
    assert np.isfinite(mid).all() and np.isfinite(d_w).all() and np.isfinite(d_P).all()
    np.testing.assert_allclose(mid[:, 0], [0.0, HI, 0.0])  # whole range, the top, whole range
