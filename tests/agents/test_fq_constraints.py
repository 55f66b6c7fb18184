"""Berenji's FQ-learning with fuzzy constraints on the fuzzy navigation task."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.spaces import Discrete

import envs  # noqa: F401  (registers fuzzyrl/FuzzyNavigation-v0)
from fuzzyrl.agents.fq_constraints import FQConstraints, FQConstraintsConfig
from fuzzyrl.train.loop import learn
from fuzzyrl.train.records import episode_seed


def greedy_test(agent, env, episodes):
    """Greedy episodes: how many broke a hard constraint, arrived, and walked on the weak floor."""
    violated = arrived = on_floor = 0
    weak = env.unwrapped._weak
    for i in range(episodes):
        obs, _ = env.reset(seed=episode_seed(agent.seed, i, stream=1))
        hit = floor = False
        while True:
            obs, _, terminated, truncated, info = env.step(agent.predict(obs))
            hit |= info["violation"]
            floor |= bool(weak[obs])
            if terminated or truncated:
                break
        violated += hit
        arrived += terminated
        on_floor += floor
    return violated, arrived, on_floor


#: (use the constraint, the robot's load): the constrained learner light and heavy, and the
#: same learner without the constraint.
CASES = [(True, 0.0), (False, 0.0), (True, 80.0)]


@pytest.fixture(scope="module")
def trained():
    out = {}
    for use, load in CASES:
        env = gym.make("fuzzyrl/FuzzyNavigation-v0", load=load)
        agent = FQConstraints(
            env.observation_space,
            env.action_space,
            seed=0,
            config=FQConstraintsConfig(use_constraint=use),
        )
        learn(agent, env, total_episodes=600)
        out[use, load] = env, agent
    return out


def test_the_greedy_policy_never_violates_the_hard_constraint(trained):
    env, agent = trained[True, 0.0]
    violated, arrived, on_floor = greedy_test(agent, env, 1000)
    assert violated == 0
    assert arrived == 1000  # and it still reaches the door's vicinity every time
    assert on_floor > 100  # a light robot may take the detour over the weak floor


def test_without_the_constraint_the_same_learner_violates_it(trained):
    env, agent = trained[False, 0.0]
    violated, arrived, _ = greedy_test(agent, env, 1000)
    assert arrived == 1000
    assert violated > 500  # the shortest way runs through the hazard


def test_a_heavy_robot_keeps_off_the_weak_floor(trained):
    # "the load must not be substantially heavier than w": 80 > 1.2 · 50, so μ_W = 0 there
    env, agent = trained[True, 80.0]
    violated, arrived, on_floor = greedy_test(agent, env, 1000)
    assert violated == 0 and on_floor == 0 and arrived == 1000


def test_fq_values_are_capped_by_the_constraint(trained):
    env, agent = trained[True, 0.0]
    u = env.unwrapped
    for cell in range(u.observation_space.n):
        assert (agent.FQ[cell] <= u.constraint(cell) + 1e-12).all()
    # moves into the hazard's core keep FQ = 0; the detour has value
    core = np.flatnonzero(u.clearance(u._cells) == 0.0)
    into_core = np.isin(u._next, core)
    assert (agent.FQ[into_core] == 0.0).all()
    start = int(u._starts[0])
    assert agent.FQ[start].max() > 0.0


def test_the_update_is_the_confluence_with_the_constraint():
    cfg = FQConstraintsConfig(discount=0.5, learning_rate=1.0)
    agent = FQConstraints(Discrete(2), Discrete(2), config=cfg)
    agent.on_episode_start(0, {"constraint": np.array([0.3, 1.0])})
    agent.FQ[1] = [0.8, 0.2]
    agent.observe(0, 0, 0.1, 1, False, False, {"constraint": np.array([1.0, 1.0])})
    assert agent.FQ[0, 0] == pytest.approx(0.3)  # min(0.1 + 0.5·0.8, 0.3)
    agent.on_episode_start(0, {"constraint": np.array([0.3, 1.0])})
    agent.observe(0, 1, 0.1, 1, True, False, {"constraint": np.array([1.0, 1.0])})
    assert agent.FQ[0, 1] == pytest.approx(0.1)  # terminated: no bootstrap
