"""Tabular control (Q-learning, SARSA, Q(λ)) on the worked example, and the discretiser."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.spaces import Discrete

from fuzzyrl.agents.discretize import UniformDiscretizer
from fuzzyrl.agents.tabular_q import QLambda, QLearning, Sarsa, TabularConfig
from fuzzyrl.train.loop import learn


@pytest.mark.parametrize("exploration", ["epsilon_greedy", "boltzmann"])
def test_q_learning_with_exploration_recovers_q_star(worked_example, worked_env, exploration):
    cfg = TabularConfig(
        discount=0.9, learning_rate=0.2, exploration=exploration, epsilon=0.3, temperature=0.5
    )
    agent = QLearning(Discrete(4), Discrete(2), seed=1, config=cfg)
    learn(agent, worked_env, total_steps=4000)
    np.testing.assert_allclose(agent.Q, worked_example.Q_star, atol=1e-2)
    assert [agent.predict(s) for s in range(3)] == [0, 0, 0]


def test_q_lambda_recovers_q_star(worked_example, worked_env):
    cfg = TabularConfig(discount=0.9, learning_rate=0.2, trace_decay=0.8, epsilon=0.3)
    agent = QLambda(Discrete(4), Discrete(2), seed=2, config=cfg)
    learn(agent, worked_env, total_steps=4000)
    np.testing.assert_allclose(agent.Q, worked_example.Q_star, atol=1e-2)


def test_sarsa_learns_the_values_of_its_own_epsilon_greedy_policy(worked_example, worked_env):
    # on-policy: Q tends to Q^π of the ε-greedy policy, below Q* where exploration costs
    eps = 0.5
    cfg = TabularConfig(discount=0.9, learning_rate=0.05, epsilon=eps)
    agent = Sarsa(Discrete(4), Discrete(2), seed=3, config=cfg)
    learn(agent, worked_env, total_steps=6000)
    # Q^π(3, b) = -1 + γ V^π(3), V^π(3) = (1-ε/2)·1 + ε/2·Q^π(3, b): -0.419 (Q* is -0.1)
    q3b = (-1 + 0.9 * (1 - eps / 2)) / (1 - 0.9 * eps / 2)
    assert agent.Q[2, 1] == pytest.approx(q3b, abs=0.2)  # a noisy target: ±0.7 a step
    assert agent.Q[2, 1] < worked_example.Q_star[2, 1] - 0.1
    assert [agent.predict(s) for s in range(3)] == [0, 0, 0]


def test_termination_is_not_bootstrapped_but_truncation_is():
    agent = QLearning(
        Discrete(2), Discrete(1), config=TabularConfig(discount=0.5, learning_rate=1.0)
    )
    agent.Q[1, 0] = 10.0
    agent.observe(0, 0, 1.0, 1, True, False, {})
    assert agent.Q[0, 0] == 1.0
    agent.observe(0, 0, 1.0, 1, False, True, {})
    assert agent.Q[0, 0] == 6.0


def test_uniform_discretiser_cells_and_flat_index():
    d = UniformDiscretizer([0.0, -1.0], [1.0, 1.0], [4, 2])
    assert d.n_states == 8
    assert d([0.0, -1.0]) == 0
    assert d([0.3, 0.5]) == 1 * 2 + 1
    assert d([5.0, -7.0]) == 3 * 2 + 0  # outside: the edge cells
    np.testing.assert_array_equal(d(np.array([[0.99, 0.99], [0.26, -0.01]])), [7, 2])
    with pytest.raises(ValueError, match="finite"):
        UniformDiscretizer.from_space(gym.make("CartPole-v1").observation_space, 3)
