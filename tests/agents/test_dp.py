"""DP on array models: the worked example of seed 003 and Gymnasium's FrozenLake table."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from fuzzyrl.agents.dp import (
    model_from_table,
    policy_evaluation,
    policy_iteration,
    q_from_v,
    value_iteration,
)


def test_value_iteration_recovers_the_stated_q_star(worked_example):
    ex = worked_example
    res = value_iteration(ex.P, ex.R, ex.gamma)
    np.testing.assert_allclose(res.Q, ex.Q_star, atol=1e-6)
    assert res.policy[:3].tolist() == [0, 0, 0]  # h*(x) = a everywhere


def test_policy_iteration_recovers_the_stated_q_star_from_the_worst_start(worked_example):
    ex = worked_example
    res = policy_iteration(ex.P, ex.R, ex.gamma, policy0=np.array([1, 1, 1, 0]))
    np.testing.assert_allclose(res.Q, ex.Q_star, atol=1e-6)
    assert res.policy[:3].tolist() == [0, 0, 0]
    assert res.iterations >= 2  # it had to improve the all-b policy


def test_policy_evaluation_of_the_tutorials_policy(worked_example):
    # h(1) = b, h(2) = b, h(3) = a: Q^h(1, b) = 0.81 (the tutorial's hand computation)
    ex = worked_example
    V = policy_evaluation(ex.P, ex.R, ex.gamma, np.array([1, 1, 0, 0]))
    assert q_from_v(ex.P, ex.R, ex.gamma, V)[0, 1] == pytest.approx(0.81, abs=1e-9)
    # a stochastic policy: 50/50 in every state
    V_half = policy_evaluation(ex.P, ex.R, ex.gamma, np.full((4, 2), 0.5))
    direct = np.linalg.solve(np.eye(4) - ex.gamma * 0.5 * ex.P.sum(axis=1), 0.5 * ex.R.sum(axis=1))
    np.testing.assert_allclose(V_half, direct, atol=1e-9)


@pytest.mark.parametrize("slippery", [True, False])
def test_value_iteration_on_frozen_lake_matches_a_linear_solve(slippery):
    env = gym.make("FrozenLake-v1", is_slippery=slippery)
    u = env.unwrapped
    S, A = u.observation_space.n, u.action_space.n
    P, R = model_from_table(u.P, S, A)
    gamma = 0.95
    res = value_iteration(P, R, gamma)
    # independent: V^π = (I - γ P_π)^-1 r_π for the resulting greedy policy
    rows = np.arange(S)
    V_lin = np.linalg.solve(np.eye(S) - gamma * P[rows, res.policy], R[rows, res.policy])
    np.testing.assert_allclose(res.V, V_lin, atol=1e-8)
    assert res.V[S - 1] == 0.0 and res.V[0] > 0.0  # the goal is terminal; the start can reach it
    # and the policy is optimal: policy iteration agrees on the values
    np.testing.assert_allclose(policy_iteration(P, R, gamma).V, res.V, atol=1e-8)


def test_a_bad_model_is_refused(worked_example):
    P = worked_example.P.copy()
    P[0, 0, 0] = 0.5
    with pytest.raises(ValueError, match="probability distribution"):
        value_iteration(P, worked_example.R, 0.9)
