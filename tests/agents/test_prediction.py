"""First-visit Monte Carlo and TD(λ) prediction against DP policy evaluation."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.spaces import Discrete

from fuzzyrl.agents.dp import policy_evaluation
from fuzzyrl.agents.monte_carlo import FirstVisitMC, MCConfig, first_visit_returns
from fuzzyrl.agents.td_prediction import TDConfig, TDPrediction
from fuzzyrl.train.loop import learn


def coin(obs, rng):
    """a or b at random in states 1 and 2, a in state 3 (low-variance returns, exact DP values)."""
    return 0 if obs == 2 else int(rng.integers(2))


@pytest.fixture
def v_coin(worked_example):
    ex = worked_example
    pi = np.array([[0.5, 0.5], [0.5, 0.5], [1.0, 0.0], [1.0, 0.0]])
    V = policy_evaluation(ex.P, ex.R, ex.gamma, pi)
    np.testing.assert_allclose(V[:3], [0.5 + 0.45 * 0.95, 0.95, 1.0])  # by hand
    return V


def test_first_visit_returns_count_only_first_visits():
    t, G = first_visit_returns([0, 1, 0, 2], [1.0, 0.0, 2.0, 4.0], gamma=0.5)
    assert t.tolist() == [0, 1, 3]
    # G_0 = 1 + 0.5·0 + 0.25·2 + 0.125·4, G_1 = 0 + 0.5·2 + 0.25·4, G_3 = 4
    np.testing.assert_allclose(G, [2.0, 2.0, 4.0])


def test_first_visit_mc_estimates_v_and_q_of_the_random_policy(worked_example, worked_env, v_coin):
    mc = FirstVisitMC(coin, Discrete(4), Discrete(2), seed=0, config=MCConfig(discount=0.9))
    learn(mc, worked_env, total_episodes=2000)
    np.testing.assert_allclose(mc.V[:3], v_coin[:3], atol=0.01)
    ex = worked_example
    q_coin = ex.R + ex.gamma * ex.P @ v_coin
    np.testing.assert_allclose(mc.Q[:2], q_coin[:2], atol=0.01)
    assert mc.Q[2, 0] == 1.0
    assert np.isnan(mc.V[3]) and np.isnan(mc.Q[2, 1])  # never visited


@pytest.mark.parametrize(
    ("lam", "traces"), [(0.0, "accumulating"), (0.8, "accumulating"), (0.8, "replacing")]
)
def test_td_prediction_converges_to_v_of_the_random_policy(worked_env, v_coin, lam, traces):
    cfg = TDConfig(discount=0.9, learning_rate=0.02, trace_decay=lam, traces=traces)
    td = TDPrediction(coin, Discrete(4), Discrete(2), seed=1, config=cfg)
    learn(td, worked_env, total_episodes=2000)
    np.testing.assert_allclose(td.V[:3], v_coin[:3], atol=0.01)
    assert td.V[3] == 0.0


def test_td_lambda_one_step_updates_by_hand():
    td = TDPrediction(
        coin,
        Discrete(3),
        Discrete(2),
        config=TDConfig(discount=0.5, learning_rate=0.5, trace_decay=1.0),
    )
    td.V[:] = [0.0, 2.0, 4.0]
    td.observe(0, 0, 1.0, 1, False, False, {})  # δ = 1 + 1 - 0 = 2: V0 += 0.5·2·1
    assert td.V.tolist() == [1.0, 2.0, 4.0]
    td.observe(1, 0, 0.0, 2, True, False, {})  # terminated: δ = 0 - 2 = -2, e = [0.5, 1, 0]
    np.testing.assert_allclose(td.V, [0.5, 1.0, 4.0])
