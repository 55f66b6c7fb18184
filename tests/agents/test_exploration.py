"""Greedy, ε-greedy and Boltzmann selection: frequencies against the stated probabilities."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.agents.exploration import (
    ExplorationConfig,
    Explorer,
    boltzmann_probabilities,
    epsilon_greedy_probabilities,
    greedy,
)

N = 20_000


def frequencies(choices, n_actions):
    return np.bincount(np.asarray(choices).ravel(), minlength=n_actions) / np.size(choices)


def test_greedy_breaks_ties_uniformly_and_row_wise():
    rng = np.random.default_rng(0)
    q = np.tile([1.0, 3.0, 3.0, 0.0], (N, 1))
    f = frequencies(greedy(q, rng), 4)
    assert f[0] == f[3] == 0.0 and f[1] == pytest.approx(0.5, abs=0.02)
    assert greedy(np.array([[0.0, 1.0], [2.0, 1.0]]), rng).tolist() == [1, 0]


def test_epsilon_greedy_frequencies_match_its_probabilities():
    q = np.tile([0.0, 2.0, 1.0], (N, 1))
    p = epsilon_greedy_probabilities(q[0], 0.3)
    np.testing.assert_allclose(p, [0.1, 0.8, 0.1])
    f = frequencies(Explorer("epsilon_greedy", 0.3).select(q, np.random.default_rng(1)), 3)
    np.testing.assert_allclose(f, p, atol=0.015)


def test_boltzmann_frequencies_match_exp_q_over_t():
    q = np.tile([0.0, 1.0, 2.0], (N, 1))
    p = boltzmann_probabilities(q[0], 0.5)
    np.testing.assert_allclose(p, np.exp([0, 2, 4]) / np.exp([0, 2, 4]).sum())
    f = frequencies(Explorer("boltzmann", 0.5).select(q, np.random.default_rng(2)), 3)
    np.testing.assert_allclose(f, p, atol=0.015)
    # huge values do not overflow
    assert np.isfinite(boltzmann_probabilities(np.array([1e6, 1e6 + 1]), 0.01)).all()
    with pytest.raises(ValueError, match="positive"):
        boltzmann_probabilities(q, 0.0)


def test_decay_schedule_and_config():
    ex = ExplorationConfig(
        exploration="boltzmann", temperature=2.0, exploration_decay=0.5, min_exploration=0.3
    ).explorer()
    levels = []
    for _ in range(4):
        ex.end_episode()
        levels.append(ex.level)
    assert levels == [1.0, 0.5, 0.3, 0.3]
    with pytest.raises(ValueError, match="unknown exploration"):
        Explorer("softmax", 1.0)
