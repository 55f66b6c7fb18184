"""Perception-based linear fuzzy Q with TD(λ): consistency with the engine, batching, learning."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl import load_rulebase
from fuzzyrl.agents.prl import PerceptionQ, PRLConfig
from fuzzyrl.fuzzy.compiled import CompiledFIS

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


def test_q_is_the_learned_rulebases_tsk_output_and_candidates_are_one_batch():
    pq = make()
    pq.theta[0] = [1.0, -2.0, 3.0, 0.5]
    X = np.random.default_rng(1).random((1, 8, 2))
    F = pq.features(X)
    assert F.shape == (1, 8, 4)
    np.testing.assert_allclose(F.sum(axis=-1), 1.0)  # normalised applicabilities
    learned = CompiledFIS(pq.rulebase())
    np.testing.assert_allclose(pq.values(F)[0], learned(X[0])[:, 0], atol=1e-12)
    calls = []
    original = pq.fis.strengths
    pq.fis.strengths = lambda X: calls.append(len(X)) or original(X)
    X = np.random.default_rng(2).random((1, 8, 2))
    k, _ = pq.choose(X, explore=False)
    assert calls == [8]  # all candidates in one engine call
    pq.choose(X)
    assert calls == [8]  # the last features are kept
    assert k.tolist() == [int(np.argmax(learned(X[0])[:, 0]))]


def test_td_lambda_step_by_hand():
    pq = make(discount=0.5, learning_rate=0.5, trace_decay=0.5)
    f0 = np.array([[1.0, 0.0, 0.0, 0.0]])
    f1 = np.array([[[0.0, 1.0, 0.0, 0.0]]])
    go, stop = np.array([False]), np.array([True])
    d = pq.update(f0, [1.0], f1, go)  # δ = 1: θ1 = 0.5
    assert d.tolist() == [1.0] and pq.theta.tolist() == [[0.5, 0.0, 0.0, 0.0]]
    d = pq.update(f1[0], [0.0], f1, stop)  # terminal: δ = 0 - 0 = 0
    assert d.tolist() == [0.0]
    d = pq.update(f1[0], [2.0], f1, stop)  # δ = 2; e = 0.25·(0.25·f0 + f1) + f1
    np.testing.assert_allclose(pq.e, [[0.0625, 1.25, 0, 0]])
    np.testing.assert_allclose(pq.theta, [[0.5 + 0.0625, 1.25, 0, 0]])
    pq.start_episode()
    assert not pq.e.any()


def test_shared_theta_takes_the_learners_steps_in_turn():
    # two learners on one θ: the second one's δ sees the first one's step
    rb = load_rulebase("perception.yaml", text=PERCEPTION)
    config = PRLConfig(discount=0.0, learning_rate=0.5)
    pq = PerceptionQ(rb, config, np.random.default_rng(0), n=2, shared=True)
    chosen = np.array([[1.0, 0.0, 0.0, 0.0], [0.5, 0.5, 0.0, 0.0]])
    delta = pq.update(chosen, [1.0, 1.0], np.zeros((2, 3, 4)), np.array([True, True]))
    # first: δ = 1, θ = (0.5, 0, 0, 0); second: δ = 1 - 0.25 = 0.75, θ += 0.375 (0.5, 0.5)
    np.testing.assert_allclose(delta, [1.0, 0.75])
    np.testing.assert_allclose(pq.theta, [[0.6875, 0.1875, 0.0, 0.0]])
    own = PerceptionQ(rb, config, np.random.default_rng(0), n=2)
    own.update(chosen, [1.0, 1.0], np.zeros((2, 3, 4)), np.array([True, True]))
    np.testing.assert_allclose(own.theta, [[0.5, 0.0, 0.0, 0.0], [0.25, 0.25, 0.0, 0.0]])
    assert len(own.rulebases()) == 2 and len(pq.rulebases()) == 1


@pytest.mark.parametrize("lam", [0.0, 0.9])
def test_learns_to_prefer_high_demand_and_low_crowding(lam):
    # a one-step choice among 8 candidates with reward demand - crowd: exactly representable
    # (θ = [0, -1, 1, 0] on the bilinear features), so TD recovers it and the greedy choice is right
    pq = make(discount=0.9, learning_rate=0.2, trace_decay=lam, epsilon=0.3)
    rng = np.random.default_rng(2)
    stop = np.array([True])
    for _ in range(3000):
        X = rng.random((1, 8, 2))
        k, F = pq.choose(X)
        pq.update(F[:, k[0]], X[:, k[0], 0] - X[:, k[0], 1], F, stop)
    np.testing.assert_allclose(pq.theta[0], [0.0, -1.0, 1.0, 0.0], atol=0.05)
    X = rng.random((200, 8, 2))
    picks = [pq.choose(x[None], explore=False)[0][0] for x in X]
    best = np.argmax(X[..., 0] - X[..., 1], axis=1)
    assert np.mean(np.array(picks) == best) > 0.9
    learned = pq.rulebase()
    assert learned.variable("Q").term("q3").params[0] == pytest.approx(1.0, abs=0.05)


def test_refuses_non_constant_consequents():
    text = PERCEPTION.replace("q1: constant 0", "q1: singleton 0")
    with pytest.raises(ValueError, match="constants"):
        PerceptionQ(load_rulebase("p.yaml", text=text), PRLConfig(), np.random.default_rng(0))
