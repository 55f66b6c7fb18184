"""Continuous cart-pole: equality with CartPole-v1, friction, episode ends, vector env."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from envs.cartpole_continuous import CartPoleContinuousEnv, CartPoleContinuousVectorEnv

ENV_ID = "fuzzyrl/CartPoleContinuous-v0"


def _bang_bang(bit: int) -> np.ndarray:
    return np.array([10.0 if bit else -10.0], dtype=np.float32)


def test_matches_gymnasium_cartpole_for_1000_random_steps() -> None:
    ref = gym.make("CartPole-v1").unwrapped
    ours = gym.make(ENV_ID).unwrapped
    bits = np.random.default_rng(7).integers(0, 2, size=1000)
    ref.reset(seed=11)
    ours.reset(seed=11)
    episodes = 0
    for bit in bits:
        _, _, ref_done, _, _ = ref.step(int(bit))
        _, reward, done, truncated, info = ours.step(_bang_bang(bit))
        np.testing.assert_allclose(ours.state, ref.state, rtol=0, atol=1e-12)
        assert done == ref_done == info["failure"]
        assert reward == 1.0 and not truncated
        if done:
            episodes += 1
            ref.reset()
            ours.reset()
    assert episodes > 10  # random pushes fail quickly: the resets were exercised too


def test_friction_changes_dynamics_as_barto() -> None:
    plain = CartPoleContinuousEnv()
    rough = CartPoleContinuousEnv(friction=True)
    start = np.array([0.0, 0.5, 0.05, -0.3])
    for env in (plain, rough):
        env.reset(seed=0)
        env.state = start.copy()
        env.step(np.array([2.0], dtype=np.float32))
    # Barto et al. 1983: friction opposes the cart velocity (μ_c sgn ẋ) and the pole velocity.
    m, l, mc, g = 0.1, 0.5, 1.0, 9.8
    x, x_dot, th, th_dot = start
    total = m + mc
    th_acc = (
        g * np.sin(th)
        + np.cos(th) * (-2.0 - m * l * th_dot**2 * np.sin(th) + 0.0005 * np.sign(x_dot)) / total
        - 0.000002 * th_dot / (m * l)
    ) / (l * (4 / 3 - m * np.cos(th) ** 2 / total))
    x_acc = 2.0 + m * l * (th_dot**2 * np.sin(th) - th_acc * np.cos(th)) - 0.0005 * np.sign(x_dot)
    x_acc /= total
    expected = start + 0.02 * np.array([x_dot, x_acc, th_dot, th_acc])
    np.testing.assert_allclose(rough.state, expected, rtol=0, atol=1e-14)
    assert not np.allclose(plain.state, rough.state, rtol=0, atol=1e-9)


def test_failure_terminates_and_horizon_truncates() -> None:
    env = CartPoleContinuousEnv(max_episode_steps=3, sutton_barto_reward=True)
    env.reset(seed=0)
    results = [env.step(np.zeros(1, dtype=np.float32)) for _ in range(3)]
    assert [r[3] for r in results] == [False, False, True]
    assert all(not r[2] and r[1] == 0.0 for r in results)
    env.reset(seed=0)
    env.state = np.array([0.0, 0.0, 0.2094, 1.0])
    _, reward, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
    assert terminated and info["failure"] and reward == -1.0 and not truncated


def test_force_is_clipped_to_the_box() -> None:
    a, b = CartPoleContinuousEnv(), CartPoleContinuousEnv()
    a.reset(seed=3)
    b.reset(seed=3)
    a.step(np.array([50.0], dtype=np.float32))
    b.step(np.array([10.0], dtype=np.float32))
    np.testing.assert_array_equal(a.state, b.state)


@pytest.mark.parametrize("friction", [False, True])
def test_check_env(friction: bool) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # advisory warnings on unbounded/unnormalised boxes
        check_env(CartPoleContinuousEnv(friction=friction, render_mode="rgb_array"))


def test_render_rgb_array() -> None:
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 2


def test_vector_env_with_one_env_equals_single_env_across_resets() -> None:
    single = CartPoleContinuousEnv()
    vector = CartPoleContinuousVectorEnv(num_envs=1)
    obs, _ = single.reset(seed=5)
    vobs, _ = vector.reset(seed=5)
    forces = np.random.default_rng(1).uniform(-10, 10, size=400).astype(np.float32)
    pending_reset = False
    episodes = 0
    for force in forces:
        vobs, vrew, vterm, vtrunc, vinfo = vector.step(np.array([[force]]))
        if pending_reset:  # NEXT_STEP autoreset: this step only resets
            obs, _ = single.reset()
            assert vrew[0] == 0.0 and not vterm[0]
            pending_reset = False
        else:
            obs, rew, term, trunc, _ = single.step(np.array([force]))
            assert (vrew[0], vterm[0], vtrunc[0], vinfo["failure"][0]) == (rew, term, trunc, term)
            pending_reset = term or trunc
            episodes += term
        np.testing.assert_array_equal(vector.state[:, 0], single.state)
        np.testing.assert_array_equal(vobs[0], obs)
    assert episodes >= 3


def test_vector_env_matches_single_envs_from_the_same_states() -> None:
    n = 8
    vector = CartPoleContinuousVectorEnv(num_envs=n, friction=True)
    vector.reset(seed=2)
    singles = []
    for column in vector.state.T:
        env = CartPoleContinuousEnv(friction=True)
        env.reset(seed=0)
        env.state = column.copy()
        singles.append(env)
    rng = np.random.default_rng(4)
    for _ in range(8):  # too few steps for any of them to fail
        forces = rng.uniform(-10, 10, size=(n, 1)).astype(np.float32)
        _, _, term, _, _ = vector.step(forces)
        assert not term.any()
        for env, force in zip(singles, forces, strict=True):
            env.step(force)
        np.testing.assert_array_equal(vector.state, np.stack([e.state for e in singles], axis=1))


def test_make_vec_uses_the_native_vector_env() -> None:
    vec = gym.make_vec(ENV_ID, num_envs=256, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, CartPoleContinuousVectorEnv)
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (256, 4) and vec.action_space.shape == (256, 1)
    frames = CartPoleContinuousVectorEnv(num_envs=2, render_mode="rgb_array")
    frames.reset(seed=0)
    assert [f.shape for f in frames.render()] == [(400, 600, 3)] * 2


def test_same_seed_same_episode() -> None:
    def episode(seed: int) -> list[float]:
        env = gym.make(ENV_ID, friction=True)
        env.reset(seed=seed)
        env.action_space.seed(seed)
        trace: list[float] = []
        done = False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            trace.extend([*obs.tolist(), reward])
            done = terminated or truncated
        return trace

    assert episode(0) == episode(0)
    assert episode(0) != episode(1)


def test_vector_env_truncates_at_the_horizon_then_autoresets() -> None:
    vector = CartPoleContinuousVectorEnv(num_envs=3, max_episode_steps=3, sutton_barto_reward=True)
    vector.reset(seed=0)
    zero = np.zeros((3, 1), dtype=np.float32)
    truncations = [vector.step(zero)[3].tolist() for _ in range(4)]
    assert truncations == [[False] * 3, [False] * 3, [True] * 3, [False] * 3]
    assert vector.steps.tolist() == [0, 0, 0]  # the fourth step was the reset
    _, reward, _, _, _ = vector.step(zero)
    assert reward.tolist() == [0.0, 0.0, 0.0] and vector.steps.tolist() == [1, 1, 1]
