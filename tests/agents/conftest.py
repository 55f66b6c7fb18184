"""Shared fixtures of the learner tests: the tutorial's worked example as arrays and as an env."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces


@dataclass
class WorkedExample:
    """Seed 003 (spec §6): states 1..4 (indices 0..3), start 1, goal 4 absorbing; actions a, b."""

    P: np.ndarray
    R: np.ndarray
    gamma: float
    Q_star: np.ndarray


@pytest.fixture
def worked_example() -> WorkedExample:
    P = np.zeros((4, 2, 4))
    R = np.zeros((4, 2))
    P[:3, 0, 3] = 1.0  # a: to the goal, reward 1
    R[:3, 0] = 1.0
    P[0, 1, 1] = P[1, 1, 2] = 1.0  # b in 1 and 2: right, no reward
    P[2, 1, 2] = 1.0  # b in 3: stays, punishment -1
    R[2, 1] = -1.0
    P[3, :, 3] = 1.0  # the goal is absorbing
    q_star = np.array([[1.0, 0.9], [1.0, 0.9], [1.0, -0.1], [0.0, 0.0]])
    return WorkedExample(P, R, 0.9, q_star)


class ArrayMDPEnv(gym.Env):
    """A Gymnasium env sampling a finite MDP ``P[s, a, s']``, ``R[s, a]`` from a start state.

    Entering a state of ``terminal`` terminates; ``start=None`` starts uniformly among the
    non-terminal states (exploring starts).
    """

    def __init__(self, P, R, terminal, start=None, max_steps=100):
        self.P, self.R = P, R
        self.terminal = np.asarray(terminal)
        self.start = start
        self.max_steps = max_steps
        self.observation_space = spaces.Discrete(P.shape[0])
        self.action_space = spaces.Discrete(P.shape[1])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        live = np.flatnonzero(~np.isin(np.arange(self.P.shape[0]), self.terminal))
        self.s = int(self.np_random.choice(live)) if self.start is None else self.start
        self.t = 0
        return self.s, {}

    def step(self, action):
        r = float(self.R[self.s, action])
        self.s = int(self.np_random.choice(self.P.shape[0], p=self.P[self.s, action]))
        self.t += 1
        return self.s, r, bool(np.isin(self.s, self.terminal)), self.t >= self.max_steps, {}


@pytest.fixture
def worked_env(worked_example):
    """The worked example as an env with exploring starts (states 1..3)."""
    return ArrayMDPEnv(worked_example.P, worked_example.R, terminal=[3])
