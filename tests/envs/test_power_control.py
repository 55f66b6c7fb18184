"""Power control: the exported MDP is the env, RVI is optimal, the baselines are beaten."""

from __future__ import annotations

import itertools
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs  # noqa: F401  (registers the ids)
from envs.power_control import (
    PowerControlEnv,
    PowerControlModel,
    best_constant_power,
    best_hump_backoff,
    constant_power_table,
    hump_backoff_power,
    relative_value_iteration,
    simulate_average_cost,
    stationary_average_cost,
    table_policy,
)

RATES = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]


def _tiny() -> PowerControlModel:
    return PowerControlModel(
        arrival_rate=0.4,
        buffer_size=2,
        alpha=1.0,
        overflow_cost=5.0,
        interference_levels=np.array([0.5, 2.0]),
        power_levels=np.array([0.0, 0.8, 2.5]),
    )


def test_relative_value_iteration_equals_brute_force_enumeration() -> None:
    model = _tiny()
    transitions, cost = model.arrays()
    states = np.arange(model.n_states)
    costs = {
        actions: stationary_average_cost(transitions[states, actions], cost[states, actions])
        for actions in itertools.product(range(3), repeat=model.n_states)
    }
    best_actions = min(costs, key=costs.__getitem__)
    gain, policy, values = relative_value_iteration(transitions, cost, tol=1e-12)
    assert len(costs) == 3**6
    assert gain == pytest.approx(costs[best_actions], abs=1e-9)
    assert costs[tuple(policy)] == pytest.approx(costs[best_actions], abs=1e-9)
    # h solves the average-cost optimality equation g + h = min_a (C + P h).
    np.testing.assert_allclose(gain + values, (cost + transitions @ values).min(axis=1), atol=1e-9)
    # ... and the problem is not degenerate: many policies are strictly worse.
    assert sum(c > gain + 0.1 for c in costs.values()) > 300


def test_model_rows_are_distributions_and_costs_match_the_definition() -> None:
    model = _tiny()
    transitions, cost = model.arrays()
    np.testing.assert_allclose(transitions.sum(axis=2), 1.0, atol=1e-12)
    # Empty buffer, no power: cost 0 plus the overflow of more than 2 arrivals.
    lam = model.arrival_rate
    pmf = np.exp(-lam) * lam ** np.arange(3) / np.array([1, 1, 2])
    expected_drops = lam - 2 + np.dot([2, 1, 0], pmf)
    assert cost[0, 0] == pytest.approx(5.0 * expected_drops, rel=1e-12)
    # Backlog 1 at interference 0.5 with power 2.5: α p + b + L · E[drops].
    q = 1 - np.exp(-2.5 / 0.5)
    drops_after = q * expected_drops + (1 - q) * (lam - 1 + pmf[0])
    assert cost[2, 2] == pytest.approx(2.5 + 1 + 5.0 * drops_after, rel=1e-12)


@pytest.mark.parametrize(("backlog", "level", "power"), [(0, 1, 0.0), (1, 0, 0.8), (2, 1, 2.5)])
def test_env_one_slot_law_equals_exported_arrays(backlog: int, level: int, power: float) -> None:
    model = _tiny()
    env = PowerControlEnv(
        arrival_rate=0.4,
        buffer_size=2,
        overflow_cost=5.0,
        interference_range=(0.5, 2.0),
        n_interference_levels=2,
        max_power=2.5,
    )
    transitions, cost = model.arrays()
    state = backlog * 2 + level
    action = int(np.flatnonzero(model.power_levels == power)[0])
    n = 20_000
    counts = np.zeros(model.n_states)
    total_cost = 0.0
    env.reset(seed=backlog)
    for _ in range(n):
        env.reset(options={"backlog": backlog, "interference": [0.5, 2.0][level]})
        obs, reward, *_ = env.step(np.array([power], dtype=np.float32))
        counts[int(obs[0]) * 2 + int(obs[1] == 2.0)] += 1
        total_cost -= reward
    expected = transitions[state, action]
    np.testing.assert_allclose(counts / n, expected, atol=4 * np.sqrt(0.25 / n))
    assert total_cost / n == pytest.approx(cost[state, action], abs=0.1)


def test_optimal_policy_cost_is_reached_in_simulation() -> None:
    env = PowerControlEnv(arrival_rate=0.4)
    optimum = env.optimal_policy()
    policy = table_policy(optimum.policy, env.interference_levels)
    simulated = simulate_average_cost(env, policy, n_steps=40_000, seed=0)
    assert simulated == pytest.approx(optimum.average_cost, rel=0.05)
    assert env.model().policy_cost(optimum.policy) == pytest.approx(optimum.average_cost, rel=1e-6)


@pytest.mark.parametrize("rate", [0.1, 0.6])
def test_continuous_optimum_is_the_limit_of_finer_power_grids(rate: float) -> None:
    coarse = PowerControlEnv(arrival_rate=rate, n_power_levels=11).optimal_policy().average_cost
    fine = PowerControlEnv(arrival_rate=rate, n_power_levels=401).optimal_policy().average_cost
    env = PowerControlEnv(arrival_rate=rate)
    floor = env.optimal_policy(continuous=True)
    assert floor.average_cost < fine < coarse
    assert fine - floor.average_cost < 0.05 * (coarse - floor.average_cost)
    assert env.model().policy_cost(floor.policy) == pytest.approx(floor.average_cost, rel=1e-7)
    hump = floor.policy[1]  # backlog 1: power rises with interference, then backs off
    peak = int(np.argmax(hump))
    assert 0 < peak < len(hump) - 1 and hump[-1] < hump[peak]


@pytest.mark.parametrize("rate", RATES)
def test_optimal_beats_every_baseline(rate: float) -> None:
    env = PowerControlEnv(arrival_rate=rate)
    model = env.model()
    optimal = env.optimal_policy().average_cost
    assert env.optimal_policy(continuous=True).average_cost <= optimal
    zero = model.policy_cost(constant_power_table(model, 0.0))
    _, constant = best_constant_power(model)
    _, heuristic = best_hump_backoff(model, env.max_power)
    assert optimal <= heuristic + 1e-9 and optimal <= constant + 1e-9 and optimal < zero
    assert heuristic < constant  # the back-off shape is worth something over a constant power


def test_hump_backoff_rises_then_falls_and_grows_with_backlog() -> None:
    interference = np.linspace(0.05, 6.0, 200)
    small = hump_backoff_power(2, interference, urgency=1.0, alpha=1.0, max_power=100.0)
    large = hump_backoff_power(4, interference, urgency=1.0, alpha=1.0, max_power=100.0)
    peak = int(np.argmax(small))
    assert 0 < peak < len(interference) - 1
    assert np.all(np.diff(small[: peak + 1]) >= 0) and np.all(np.diff(small[peak:]) <= 0)
    assert small[-1] == 0.0  # back-off: no power when the channel is too bad
    assert large.max() > small.max() and np.argmax(large) > peak
    assert np.all(hump_backoff_power(0, interference, 1.0, 1.0, 100.0) == 0.0)


def test_overflow_drops_are_charged() -> None:
    env = PowerControlEnv(arrival_rate=30.0, buffer_size=3, overflow_cost=7.0, alpha=2.0)
    env.reset(seed=1)
    _, reward, _, _, info = env.step(np.array([1.5], dtype=np.float32))
    assert info["dropped"] > 20  # about 30 arrivals to an empty buffer of 3
    assert -reward == pytest.approx(2.0 * 1.5 + 0 + 7.0 * info["dropped"])
    obs, reward, _, _, info = env.step(np.array([0.0], dtype=np.float32))
    assert obs[0] == 3 and -reward == pytest.approx(3 + 7.0 * info["dropped"])


def test_check_env_and_same_seed_same_episode() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # advisory: the power box is not normalised
        check_env(PowerControlEnv())
        check_env(PowerControlEnv(discrete_interference=False))

    def episode(seed: int) -> list[tuple[float, ...]]:
        env = gym.make("fuzzyrl/PowerControl-v0", arrival_rate=0.5)
        obs, _ = env.reset(seed=seed)
        trace = []
        for t in range(200):
            obs, reward, _, _, info = env.step(np.array([t % 4], dtype=np.float32))
            trace.append((*obs, reward, info["average_cost"]))
        return trace

    assert episode(3) == episode(3)
    assert episode(3) != episode(4)
