"""The fuzzy navigation env: memberships, dynamics, termination and the Gymnasium API."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs  # noqa: F401
from envs.fuzzy_navigation import FuzzyNavigationEnv


def test_passes_gymnasium_env_checker():
    check_env(gym.make("fuzzyrl/FuzzyNavigation-v0").unwrapped, skip_render_check=True)


def test_memberships():
    env = FuzzyNavigationEnv()
    assert env.goal_membership(np.array([10, 3])) == 1.0
    assert env.goal_membership(np.array([9, 3])) == pytest.approx(0.5)
    assert env.goal_membership(np.array([0, 3])) == 0.0
    assert env.clearance(np.array([5, 3])) == 0.0  # the core
    assert env.clearance(np.array([6, 4])) == 0.0  # √2 < core radius 1.5
    assert env.clearance(np.array([7, 3])) == pytest.approx(1 / 3)  # (2 - 1.5) / 1.5
    assert env.clearance(np.array([0, 0])) == 1.0
    # the constraint of a move is the clearance of the cell it leads to
    cell = 3 * 11 + 3  # (3, 3): east leads to (4, 3), in the core
    np.testing.assert_allclose(
        env.constraint(cell), env.clearance(np.array([[3, 4], [4, 3], [3, 2], [2, 3]]))
    )
    assert env.constraint(cell)[1] == 0.0


def test_dynamics_walls_termination_and_info():
    env = FuzzyNavigationEnv(max_episode_steps=5)
    obs, info = env.reset(seed=3)
    x, y = obs % 11, obs // 11
    assert x < 2 and info["goal"] == 0.0 and info["constraint"].shape == (4,)
    obs2, r, term, trunc, info = env.step(3)  # west
    assert obs2 == y * 11 + max(x - 1, 0) and r == 0.0 and not term
    for _ in range(4):
        _, _, term, trunc, info = env.step(3)
    assert trunc and not term
    # from next to the door, east enters its vicinity: reward μ_G, terminated
    env.reset(seed=0)
    env._cell = 3 * 11 + 9
    obs, r, term, trunc, info = env.step(1)
    assert obs == 3 * 11 + 10 and r == 1.0 and term and not trunc
    assert info["violation"] is False and info["clearance"] == 1.0


def test_walking_through_the_hazard_is_reported_not_punished():
    env = FuzzyNavigationEnv()
    env.reset(seed=0)
    env._cell = 3 * 11 + 3
    _, r, term, _, info = env.step(1)  # into (4, 3)
    assert info["violation"] and info["clearance"] == 0.0 and r == 0.0 and not term


def test_door_choice_moves_the_goal():
    env = FuzzyNavigationEnv(door=1)
    assert env.goal_membership(np.array([10, 6])) == 1.0
    assert env.goal_membership(np.array([10, 3])) == 0.0
    with pytest.raises(ValueError, match="door"):
        FuzzyNavigationEnv(door=2)


def test_the_load_constraint_on_the_weak_floor():
    light, heavy = FuzzyNavigationEnv(load=20.0), FuzzyNavigationEnv(load=80.0)
    assert light.load_membership(50.0) == 1.0
    assert light.load_membership(55.0) == pytest.approx(0.5)  # 10 % over w of a 20 % tolerance
    assert light.load_membership(60.0) == 0.0
    cell = 0 * 11 + 2  # (2, 0): east leads onto the weak floor at (3, 0)
    assert light.constraint(cell)[1] == 1.0 and heavy.constraint(cell)[1] == 0.0
    assert heavy.constraint(cell)[0] == 1.0  # north, (2, 1), is ordinary floor
    heavy.reset(seed=0)
    heavy._cell = cell
    _, _, _, _, info = heavy.step(1)
    assert info["overload"] and info["violation"] and not info["hazard"]
