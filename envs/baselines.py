"""Baseline policies for the PettingZoo envs and a runner measuring their reward per step.

A policy maps one agent's observation and a ``numpy.random.Generator`` to that agent's action.
The power-control baselines live with their model in :mod:`envs.power_control`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

Observation = dict[str, np.ndarray]
AgentPolicy = Callable[[Observation, np.random.Generator], Any]


def random_policy(space: spaces.Discrete | spaces.MultiDiscrete) -> AgentPolicy:
    """Uniformly random actions of ``space`` drawn from the runner's generator."""
    if isinstance(space, spaces.Discrete):
        n, start = int(space.n), int(space.start)
        return lambda _obs, rng: start + int(rng.integers(n))
    nvec = np.asarray(space.nvec)
    return lambda _obs, rng: rng.integers(nvec)


def tileworld_greedy(obs: Observation, _rng: np.random.Generator) -> int:
    """Move to the candidate cell of highest perceived demand potential (ignores the others).

    Ties go to the lowest action, so an agent that perceives no source stays where it is.
    """
    return int(np.argmax(obs["demand_potential"]))


def sensor_greedy(obs: Observation, _rng: np.random.Generator) -> np.ndarray:
    """Look at the target of largest ``x1`` and move towards the largest target potential ``y1``."""
    return np.array([np.argmax(obs["x"][:, 0]), np.argmax(obs["y"][:, 0])], dtype=np.int64)


def team_reward_per_step(env: ParallelEnv, policy: AgentPolicy, seed: int) -> float:
    """Run one episode from ``reset(seed=seed)``; return the team's (summed) reward per step.

    Every agent follows ``policy``; its randomness comes from ``default_rng(seed)``.
    """
    rng = np.random.default_rng(seed)
    observations, _ = env.reset(seed=seed)
    total, steps = 0.0, 0
    while env.agents:
        actions = {agent: policy(observations[agent], rng) for agent in env.agents}
        observations, rewards, _, _, _ = env.step(actions)
        total += sum(rewards.values())
        steps += 1
    return total / max(steps, 1)
