"""Both PettingZoo envs: the API and seed tests, and a seed fixing the whole episode."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np
import pytest
from pettingzoo import ParallelEnv
from pettingzoo.test import parallel_api_test, parallel_seed_test

from envs import sensor_allocation_v0, tileworld_v0
from envs.baselines import (
    AgentPolicy,
    random_policy,
    sensor_greedy,
    team_reward_per_step,
    tileworld_greedy,
)

FACTORIES: dict[str, Callable[..., ParallelEnv]] = {
    "tileworld radius 5": partial(tileworld_v0.parallel_env, radius=5.0),
    "tileworld unlimited": partial(tileworld_v0.parallel_env, radius=None),
    "sensor allocation": sensor_allocation_v0.parallel_env,
    "sensor allocation, range 0.8": partial(sensor_allocation_v0.parallel_env, sensor_range=0.8),
}


def random_episode(env: ParallelEnv, seed: int, policy_seed: int = 0) -> list[float]:
    """Rewards and every observed number of one random-action episode from ``reset(seed)``."""
    policy = random_policy(env.action_space(env.possible_agents[0]))
    rng = np.random.default_rng(policy_seed)
    obs, _ = env.reset(seed=seed)
    trace: list[float] = []
    while env.agents:
        obs, rewards, *_ = env.step({agent: policy(obs[agent], rng) for agent in env.agents})
        trace.extend(rewards.values())
        for agent_obs in obs.values():
            for value in agent_obs.values():
                trace.extend(np.ravel(value).tolist())
    return trace


@pytest.mark.parametrize("name", FACTORIES)
def test_pettingzoo_api_and_seed_tests(name: str) -> None:
    make = FACTORIES[name]
    parallel_api_test(make(), num_cycles=150)
    parallel_seed_test(lambda: make(max_cycles=100))


@pytest.mark.parametrize("name", FACTORIES)
def test_same_seed_same_episode_and_another_seed_differs(name: str) -> None:
    make = FACTORIES[name]
    first = random_episode(make(max_cycles=50), seed=1)
    assert first == random_episode(make(max_cycles=50), seed=1)
    assert first != random_episode(make(max_cycles=50), seed=2)
    env = make(max_cycles=50)  # reset(seed) restarts the generator: the env can be reused
    random_episode(env, seed=7)
    assert random_episode(env, seed=1) == first


@pytest.mark.parametrize(
    ("make", "greedy"),
    [
        (tileworld_v0.parallel_env, tileworld_greedy),
        (sensor_allocation_v0.parallel_env, sensor_greedy),
    ],
)
def test_baseline_runner_is_reproducible(
    make: Callable[..., ParallelEnv], greedy: AgentPolicy
) -> None:
    env = make(max_cycles=40)
    score = team_reward_per_step(env, greedy, seed=5)
    assert score == team_reward_per_step(env, greedy, seed=5) > 0
    assert score != team_reward_per_step(env, greedy, seed=6)


@pytest.mark.parametrize("name", FACTORIES)
def test_render_rgb_array(name: str) -> None:
    env = FACTORIES[name](render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    assert FACTORIES[name]().render() is None
