"""Learning curves over seeds: the median and interquartile range, finished seeds carried."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.train.curves import curve_stats


def test_a_seed_that_finished_is_carried_at_its_last_value() -> None:
    # carried: [1, 3, 5, 7], [2, 4, 4, 4], [10, 10, 10, 10]; percentiles interpolate linearly
    # between the sorted values of an episode, e.g. episode 1: 1, 2, 10 -> 1.5, 2, 6
    median, q1, q3 = curve_stats([[1, 3, 5, 7], [2, 4], [10]])
    np.testing.assert_allclose(median, [2, 4, 5, 7])
    np.testing.assert_allclose(q1, [1.5, 3.5, 4.5, 5.5])
    np.testing.assert_allclose(q3, [6, 7, 7.5, 8.5])


def test_the_curve_does_not_dip_when_a_good_seed_finishes() -> None:
    # the first seed balanced the pole at its second trial and stopped; the mean of the seeds
    # still running fell from 510 to 30 there
    median, q1, q3 = curve_stats([[10, 1000], [10, 20, 30]])
    np.testing.assert_allclose(median, [10, 510, 515])
    np.testing.assert_allclose(q1, [10, 265, 272.5])
    np.testing.assert_allclose(q3, [10, 755, 757.5])


def test_seeds_that_only_improve_give_a_curve_and_band_that_only_rise() -> None:
    rng = np.random.default_rng(0)
    runs = [np.cumsum(rng.exponential(50.0, rng.integers(1, 40))) for _ in range(9)]
    for stat in curve_stats(runs):
        assert (np.diff(stat) >= 0).all()


def test_the_band_stays_within_the_data_and_positive_on_a_log_axis() -> None:
    # carried: [1, 2], [1000, 5000], [3, 3]; mean - std would be -135.8 at episode 1
    median, q1, q3 = curve_stats([[1, 2], [1000, 5000], [3]])
    np.testing.assert_allclose(q1, [2, 2.5])
    np.testing.assert_allclose(median, [3, 3])
    np.testing.assert_allclose(q3, [501.5, 2501.5])
    rng = np.random.default_rng(1)
    runs = [rng.lognormal(3.0, 2.0, rng.integers(1, 30)) for _ in range(7)]
    carried = np.array([np.pad(r, (0, 29 - len(r)), mode="edge") for r in runs])
    median, q1, q3 = curve_stats(runs)
    lo, hi = carried[:, : len(median)].min(axis=0), carried[:, : len(median)].max(axis=0)
    assert (lo <= q1).all() and (q1 <= median).all() and (median <= q3).all() and (q3 <= hi).all()
    assert (q1 > 0).all()


def test_one_run_empty_runs_and_missing_values() -> None:
    median, q1, q3 = curve_stats([[], [4, 2]])
    np.testing.assert_array_equal(median, [4, 2])
    np.testing.assert_array_equal(q1, median)
    np.testing.assert_array_equal(q3, median)
    assert all(s.size == 0 for s in curve_stats([]))
    median, _, _ = curve_stats([[1, np.nan, 3], [3, 5]])  # NaN: no value at that episode
    np.testing.assert_allclose(median, [2, 5, 4])


@pytest.mark.parametrize("runs", [[[5.0, np.nan]], [[np.nan], [np.nan, np.nan]]])
def test_episodes_without_any_value_are_nan(runs: list[list[float]]) -> None:
    median, q1, q3 = curve_stats(runs)
    assert np.isnan(median[-1]) and np.isnan(q1[-1]) and np.isnan(q3[-1])
