"""Perception-based linear fuzzy Q with TD(λ): consistency with the engine, batching, learning."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl import load_rulebase
from fuzzyrl.agents.prl import PerceptionQ, PRLConfig

PERCEPTION = """
name: perception
inputs:
  demand:
    range: [0, 1]
    terms: {SMALL: triangle 0 0 1, LARGE: triangle 0 1 1}
  crowd:
    range: [0, 1]
    terms: {SMALL: triangle 0 0 1, LARGE: triangle 0 1 1}
outputs:
  Q:
    range: [-10, 10]
    terms: {q1: constant 0, q2: constant 0, q3: constant 0, q4: constant 0}
operators: {conjunction: product, defuzzifier: wavg}
rules:
  - if demand is SMALL and crowd is SMALL then Q is q1
  - if demand is SMALL and crowd is LARGE then Q is q2
  - if demand is LARGE and crowd is SMALL then Q is q3
  - if demand is LARGE and crowd is LARGE then Q is q4
"""


def make(**cfg):
    rb = load_rulebase("perception.yaml", text=PERCEPTION)
    return PerceptionQ(rb, PRLConfig(**cfg), np.random.default_rng(0))


def test_q_is_the_engines_tsk_output_and_candidates_are_one_batch():
    pq = make()
    pq.fis.params[pq._theta_index] = [1.0, -2.0, 3.0, 0.5]
    X = np.random.default_rng(1).random((8, 2))
    F = pq.features(X)
    assert F.shape == (8, 4)
    np.testing.assert_allclose(F.sum(axis=1), 1.0)  # normalised applicabilities
    np.testing.assert_allclose(pq.values(F), pq.fis(X)[:, 0], atol=1e-12)
    calls = []
    original = pq.fis.strengths
    pq.fis.strengths = lambda X: calls.append(len(X)) or original(X)
    k, _ = pq.choose(X, explore=False)
    assert calls == [8]  # all candidates in one engine call
    assert k == int(np.argmax(pq.fis(X)[:, 0]))


def test_td_lambda_step_by_hand():
    pq = make(gamma=0.5, learning_rate=0.5, trace_decay=0.5)
    f0 = np.array([1.0, 0.0, 0.0, 0.0])
    f1 = np.array([[0.0, 1.0, 0.0, 0.0]])
    d = pq.update(f0, 1.0, f1)  # δ = 1: θ1 = 0.5
    assert d == 1.0 and pq.theta.tolist() == [0.5, 0.0, 0.0, 0.0]
    d = pq.update(f1[0], 0.0, None)  # terminal: δ = 0 - 0 = 0
    assert d == 0.0
    d = pq.update(f1[0], 2.0, None)  # δ = 2; e = 0.25·(0.25·f0 + f1) + f1
    np.testing.assert_allclose(pq.e, [0.0625, 1.25, 0, 0])
    np.testing.assert_allclose(pq.theta, [0.5 + 0.0625, 1.25, 0, 0])
    pq.start_episode()
    assert not pq.e.any()


@pytest.mark.parametrize("lam", [0.0, 0.9])
def test_learns_to_prefer_high_demand_and_low_crowding(lam):
    # a one-step choice among 8 candidates with reward demand - crowd: exactly representable
    # (θ = [0, -1, 1, 0] on the bilinear features), so TD recovers it and the greedy choice is right
    pq = make(gamma=0.9, learning_rate=0.2, trace_decay=lam, epsilon=0.3)
    rng = np.random.default_rng(2)
    for _ in range(3000):
        X = rng.random((8, 2))
        k, F = pq.choose(X)
        pq.update(F[k], X[k, 0] - X[k, 1], None)
    np.testing.assert_allclose(pq.theta, [0.0, -1.0, 1.0, 0.0], atol=0.05)
    X = rng.random((200, 8, 2))
    picks = [pq.choose(x, explore=False)[0] for x in X]
    best = np.argmax(X[..., 0] - X[..., 1], axis=1)
    assert np.mean(np.array(picks) == best) > 0.9
    learned = pq.rulebase()
    assert learned.variable("Q").term("q3").params[0] == pytest.approx(1.0, abs=0.05)


def test_refuses_non_constant_consequents():
    text = PERCEPTION.replace("q1: constant 0", "q1: singleton 0")
    with pytest.raises(ValueError, match="constants"):
        PerceptionQ(load_rulebase("p.yaml", text=text), PRLConfig(), np.random.default_rng(0))
