"""ACFRL: the actor against the engine, the critic's features and schedules, persistence, the
back-off of the tuned power-control actor, critic convergence and learning on power control."""

from __future__ import annotations

import numpy as np
import pytest

from envs.power_control import (
    PowerControlEnv,
    PowerControlModel,
    best_constant_power,
)
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents import agent_class
from fuzzyrl.agents.acfrl import ACFRL, ACFRLConfig, TriangleGrid
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.train.loop import learn


def make_agent(rate: float, seed: int = 0, rulebase: str = "power_control_actor") -> tuple:
    env = PowerControlEnv(arrival_rate=rate)
    rb = load_rulebase(rulebase_path(rulebase))
    return ACFRL(rb, env.observation_space, env.action_space, seed=seed), env


def model_states(model: PowerControlModel) -> np.ndarray:
    b, i = np.meshgrid(np.arange(model.buffer_size + 1), model.interference_levels, indexing="ij")
    return np.stack([b.ravel(), i.ravel()], axis=1).astype(float)


def exact_cost(agent: ACFRL, model: PowerControlModel) -> float:
    """Exact average cost on the model of the agent's deterministic policy."""
    powers = [agent.predict(x)[0] for x in model_states(model)]
    return model.policy_cost(np.reshape(powers, (model.buffer_size + 1, -1)))


def test_registered():
    assert agent_class("acfrl") is ACFRL


def test_actor_output_and_gradient_match_the_engine():
    agent, _ = make_agent(0.3)
    rng = np.random.default_rng(1)
    agent.fis.params[agent.actor_index] = rng.uniform(-1.0, 8.0, 6)
    X = np.column_stack([rng.integers(1, 11, 40), rng.uniform(0.25, 8.0, 40)]).astype(float)
    grad = agent.fis.gradient(X)
    for x, y, d in zip(X, grad.outputs[:, 0], grad.d_params[:, 0], strict=True):
        F, dF = agent.actor(x)
        assert F == pytest.approx(y, abs=1e-12)
        np.testing.assert_allclose(dF, d[agent.actor_index], atol=1e-12)
    F, dF = agent.actor(np.array([0.0, 3.0]))  # empty buffer: no rule fires
    assert F == 0.0 and not dF.any()


def test_grid_features_are_a_partition_reproducing_linear_functions():
    lo, hi = np.array([0.0, 0.25]), np.array([10.0, 8.0])
    grid = TriangleGrid(lo, hi, 5)
    knots = [np.linspace(a, b, 5) for a, b in zip(lo, hi, strict=True)]
    kb, ki = np.meshgrid(*knots, indexing="ij")
    v = (2.0 * kb - 3.0 * ki + 1.0).ravel()
    for x in np.random.default_rng(0).uniform(lo, hi, (30, 2)):
        cells, values = grid.features(x)
        assert sum(values) == pytest.approx(1.0)
        assert v[cells] @ values == pytest.approx(2.0 * x[0] - 3.0 * x[1] + 1.0)


@pytest.mark.parametrize(
    "kwargs",
    [
        {
            "critic_learning_rate_power": 0.9,
            "actor_learning_rate_power": 0.8,
        },  # actor not slower than critic
        {"critic_learning_rate_power": 0.5},  # Σ α² = ∞
        {"actor_learning_rate_power": 1.1},  # Σ β < ∞
        {"sigma_min": 0.0},
    ],
)
def test_config_enforces_the_convergence_conditions(kwargs):
    with pytest.raises(ValueError):
        ACFRLConfig(**kwargs)


def test_step_sizes_are_two_timescale():
    agent, _ = make_agent(0.3)
    ratios = [agent.step_sizes(t)[1] / agent.step_sizes(t)[0] for t in (10**5, 10**7, 10**9)]
    assert agent.step_sizes(0)[1] == 0.0  # the actor waits for the critic
    assert ratios[0] > ratios[1] > ratios[2] > 0
    assert ratios[2] < ratios[0] / 10  # β/α ∝ t^-(κ_β - κ_α) → 0


def test_save_load_continues_exactly(tmp_path):
    agent, env = make_agent(0.4, seed=3)
    learn(agent, env, total_steps=12_000, progress_bar=False)  # the actor starts at 10 000
    agent.save(tmp_path / "acfrl.zip")
    loaded = ACFRL.load(tmp_path / "acfrl.zip")
    for a in (agent, loaded):
        learn(a, PowerControlEnv(arrival_rate=0.4), total_steps=2_000, progress_bar=False)
    np.testing.assert_array_equal(agent.fis.params, loaded.fis.params)
    np.testing.assert_array_equal(agent.critic_weights, loaded.critic_weights)
    np.testing.assert_array_equal(agent.actor_average, loaded.actor_average)
    assert agent.average_cost == loaded.average_cost
    assert not np.array_equal(agent.fis.params, agent.fis.initial_params)  # the actor learned


def test_tuned_actor_backs_off_when_the_channel_is_bad():
    """The shipped tuned actor: for a large backlog the power rises, then falls with i."""
    fis = CompiledFIS(load_rulebase(rulebase_path("power_control_actor_tuned")))
    i = np.linspace(0.25, 8.0, 80)
    for b in (3.0, 10.0):  # the LARGE backlog label is full from 3 packets on
        p = fis(np.column_stack([np.full_like(i, b), i]))[:, 0]
        peak = int(np.argmax(p))
        assert 0 < peak < len(i) - 1
        assert p[peak] - p[0] > 2.0  # rises with the interference ...
        assert p[peak] - p[-1] > 0.2  # ... and backs off when the channel is bad
    p_small = fis(np.column_stack([np.ones_like(i), i]))[:, 0]
    assert p_small.max() - p_small[-1] > 1.0  # a short queue backs off further


def gaussian_policy_values(model: PowerControlModel, mean: np.ndarray, sigma: float) -> tuple:
    """Exact ``(ρ, h, π)`` of ``u ~ N(mean[b, k], σ²)`` clipped to [0, 10] (``u = 0`` at b = 0).

    Solves the Poisson equation ``h + ρ = c + P h`` with ``h = 0`` at state 0 (empty buffer,
    lowest interference) and π the stationary distribution; the Gaussian is integrated by
    Gauss–Hermite quadrature.
    """
    z, w = np.polynomial.hermite_e.hermegauss(21)
    w = w / w.sum()
    u = np.clip(mean[..., None] + sigma * z, 0.0, 10.0)
    u[0] = 0.0
    rows, cost = model.backlog_dynamics(u)
    rows, cost = (rows * w[:, None]).sum(axis=-2), (cost * w).sum(axis=-1)
    K = len(model.interference_levels)
    P = np.repeat(rows, K, axis=-1).reshape(model.n_states, model.n_states) / K
    n = model.n_states
    solution = np.linalg.solve(np.column_stack([(np.eye(n) - P)[:, 1:], np.ones(n)]), cost.ravel())
    rho, h = solution[-1], solution[:-1]
    pi = np.linalg.lstsq(np.vstack([P.T - np.eye(n), np.ones(n)]), np.eye(n + 1)[-1], rcond=None)[0]
    return rho, np.concatenate([[0.0], h]), pi


def test_critic_differential_value_converges():
    """Policy evaluation at λ = 0.3 (actor and σ = 0.5 held fixed, a fast-decaying critic step
    for a short run): in the stationary-weighted L1 norm the change of h per 10 000 steps falls
    below 10 % of the typical |h|, and h and ρ approach the exact ones of the policy."""
    env = PowerControlEnv(arrival_rate=0.3)
    model = env.model()
    config = ACFRLConfig(
        sigma0=0.5,
        sigma_min=0.5,
        actor_delay=10**9,
        critic_learning_rate=0.2,
        critic_learning_rate_steps=1_000.0,
        critic_learning_rate_power=0.9,
        critic_trace_decay=0.8,
        average_learning_rate_scale=0.05,
    )
    rb = load_rulebase(rulebase_path("power_control_actor"))
    agent = ACFRL(rb, env.observation_space, env.action_space, seed=0, config=config)
    X = model_states(model)
    mean = np.array([agent.predict(x)[0] for x in X]).reshape(model.buffer_size + 1, -1)
    rho, h_exact, pi = gaussian_policy_values(model, mean, 0.5)
    scale = pi @ np.abs(h_exact)  # the typical differential value, ≈ 8.9
    changes, h = [], None
    for _ in range(10):
        learn(agent, env, total_steps=10_000, progress_bar=False)
        previous, h = h, agent.differential_value(X)
        h -= h[0]  # h is defined up to a constant: relative to the empty buffer
        if previous is not None:
            changes.append(pi @ np.abs(h - previous))
    assert changes[-1] < 0.1 * scale
    assert changes[-1] < 0.5 * changes[0]
    assert agent.average_cost == pytest.approx(rho, rel=0.05)
    assert pi @ np.abs(h - h_exact) < 0.2 * scale


def test_acfrl_beats_the_best_constant_power():
    """λ = 0.5, three seeds, 40 000 steps from the flat start (p_k = 3, 1.15 × the best
    constant's cost) with faster schedules for the short run: every learned deterministic
    policy costs less than the best constant power (exactly, on the model)."""
    env = PowerControlEnv(arrival_rate=0.5)
    model = env.model()
    _, constant = best_constant_power(model)
    config = ACFRLConfig(actor_delay=5_000, actor_learning_rate=3e-3, sigma_steps=10_000.0)
    start, learned = None, []
    for seed in range(3):
        agent = ACFRL(
            load_rulebase(rulebase_path("power_control_actor")),
            env.observation_space,
            env.action_space,
            seed=seed,
            config=config,
        )
        start = exact_cost(agent, model)
        learn(agent, env, total_steps=40_000, progress_bar=False)
        learned.append(exact_cost(agent, model))
    assert start > 1.1 * constant
    assert max(learned) < constant
