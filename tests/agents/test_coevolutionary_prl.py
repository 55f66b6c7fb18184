"""Co-evolutionary PRL: two policies, one common reward, TD(λ) traces, and learning that pays."""

from __future__ import annotations

import numpy as np
import pytest

from envs import sensor_allocation_v0
from fuzzyrl.agents.coevolutionary_prl import CoevolutionaryPRLConfig, CoevolutionaryPRLTeam
from fuzzyrl.train.loop import Loop


def observation(x: list[list[float]], y: list[list[float]]) -> dict[str, np.ndarray]:
    """A sensor-allocation observation: ``x`` per candidate target, ``y`` per direction."""
    return {"x": np.asarray(x, dtype=np.float32), "y": np.asarray(y, dtype=np.float32)}


#: two targets (x1, x2) and two directions (y1, y2), at the corners of the rulebases' ranges.
OBS = observation([[0.0, 0.0], [3.0, 0.0]], [[4.0, 2.0], [0.0, 2.0]])


def team_of(agents: list[str], seed: int = 0, **cfg) -> CoevolutionaryPRLTeam:
    """A team of the named vehicles, with the sensor-allocation env's spaces."""
    env = sensor_allocation_v0.parallel_env()
    obs, act = env.observation_space("vehicle_0"), env.action_space("vehicle_0")
    config = CoevolutionaryPRLConfig(**cfg)
    return CoevolutionaryPRLTeam(
        dict.fromkeys(agents, obs), dict.fromkeys(agents, act), seed, config
    )


@pytest.mark.parametrize("team_reward", [False, True])
def test_both_policies_learn_from_the_common_reward(team_reward):
    team = team_of(["v0", "v1"], learning_rate=0.5, discount=0.0, team_reward=team_reward)
    obs = {"v0": OBS, "v1": OBS}
    actions = {"v0": np.array([1, 0]), "v1": np.array([0, 1])}
    ends = dict.fromkeys(obs, False)
    team.observe(obs, actions, {"v0": 1.0, "v1": 3.0}, obs, ends, ends, {})
    r0, r1 = (4.0, 4.0) if team_reward else (1.0, 3.0)
    # γ = 0: θ += α r w, the vehicles in turn on the shared θ (δ of v1 sees v0's step)
    # sensor: v0 chose target 1 (x1 LARGE, x2 SMALL: rule 3), v1 target 0 (SMALL, SMALL: rule 1)
    np.testing.assert_allclose(team.policies["sensor"].theta[0], [0.5 * r1, 0, 0.5 * r0, 0])
    # motion: v0 chose direction 0 (y1 LARGE, y2 LARGE: rule 4), v1 direction 1 (rule 2)
    np.testing.assert_allclose(team.policies["motion"].theta[0], [0, 0.5 * r1, 0, 0.5 * r0])


def test_traces_follow_each_vehicle_and_are_cleared_at_an_episode_start():
    team = team_of(["v0", "v1"], learning_rate=0.0, discount=0.5, trace_decay=0.5)
    obs = {"v0": OBS, "v1": OBS}
    ends = dict.fromkeys(obs, False)
    for chosen in ([1, 0], [0, 0]):
        actions = {"v0": np.array([chosen[0], 0]), "v1": np.array([chosen[1], 0])}
        team.observe(obs, actions, dict.fromkeys(obs, 0.0), obs, ends, ends, {})
    v0, v1 = team.policies["sensor"].e
    np.testing.assert_allclose(v0, [1.0, 0, 0.25, 0])  # rule 3 then rule 1: γλ · w3 + w1
    np.testing.assert_allclose(v1, [1.25, 0, 0, 0])  # rule 1 twice
    team.on_episode_start(obs, {})
    assert not any(p.e.any() for p in team.policies.values())


def test_greedy_choices_follow_the_learned_consequents():
    team = team_of(["v0"])
    team.policies["sensor"].theta[0, 2] = 1.0  # theta3: x1 LARGE and x2 SMALL
    team.policies["motion"].theta[0, 1] = 1.0  # theta2: y1 SMALL and y2 LARGE
    action = team.predict({"v0": OBS})["v0"]
    assert action.tolist() == [1, 1]
    env = sensor_allocation_v0.parallel_env()
    obs, _ = env.reset(seed=0)
    team = team_of(env.possible_agents)
    actions = team.act(obs)
    assert all(env.action_space(a).contains(actions[a]) for a in env.agents)


def performance(team: CoevolutionaryPRLTeam, env, seed: int, steps: int) -> float:
    """Team reward per step of the greedy policies on the evaluation worlds of ``seed``."""
    loop = Loop(team, env)
    loop.run(total_steps=steps, learn=False, end_episodes=False)
    return float(loop.rewards.sum() / steps)


def test_learning_raises_team_performance():
    env = sensor_allocation_v0.parallel_env()
    gains = []
    for seed in range(2):
        team = team_of(env.possible_agents, seed=seed, trace_decay=0.9)
        before = performance(team, env, seed, 400)
        Loop(team, env).run(total_steps=4000)
        gains.append(performance(team, env, seed, 400) / before)
    assert np.mean(gains) > 1.05, gains
