"""The cart-pole vector env without autoreset: sub-env i behaves as a single env seeded seed[i]."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from envs.cartpole_continuous import CartPoleContinuousEnv, CartPoleContinuousVectorEnv


def test_disabled_autoreset_sub_envs_follow_their_own_seeds_across_resets():
    n, steps = 6, 400
    seeds = [11, 12, 13, 14, 15, 16]
    vec = CartPoleContinuousVectorEnv(n, autoreset_mode="disabled", max_episode_steps=60)
    singles = [CartPoleContinuousEnv(max_episode_steps=60) for _ in range(n)]
    assert vec.metadata["autoreset_mode"] is AutoresetMode.DISABLED
    obs, _ = vec.reset(seed=seeds)
    single_obs = [env.reset(seed=s)[0] for env, s in zip(singles, seeds, strict=True)]
    np.testing.assert_array_equal(obs, np.stack(single_obs))
    rng = np.random.default_rng(0)
    episodes = 0
    for _ in range(steps):
        forces = rng.uniform(-10, 10, (n, 1)).astype(np.float32)
        obs, reward, term, trunc, _ = vec.step(forces)
        done = term | trunc
        for i, env in enumerate(singles):
            o, r, te, tr, _ = env.step(forces[i])
            np.testing.assert_allclose(vec.state[:, i], env.state, rtol=0, atol=1e-12)
            assert (r, te, tr) == (reward[i], term[i], trunc[i])
            if te or tr:
                env.reset()  # continue the sub-env's own generator, like reset(seed=None)
        if done.any():
            episodes += int(done.sum())
            obs, _ = vec.reset(options={"reset_mask": done})
            for i in np.flatnonzero(done):
                np.testing.assert_allclose(vec.state[:, i], singles[i].state, atol=1e-12)
    assert episodes > n  # resets happened, several times


def test_disabled_autoreset_resets_only_the_masked_sub_envs():
    vec = CartPoleContinuousVectorEnv(3, autoreset_mode="disabled")
    vec.reset(seed=5)
    before = vec.state.copy()
    vec.step(np.zeros((3, 1)))
    moved = vec.state.copy()
    vec.reset(seed=[None, 7, None], options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(vec.state[:, [0, 2]], moved[:, [0, 2]])
    assert not np.allclose(vec.state[:, 1], moved[:, 1])
    single = CartPoleContinuousEnv()
    single.reset(seed=6)  # an int seed s gives sub-env i the seed s + i
    np.testing.assert_array_equal(before[:, 1], single.state)


def test_unknown_autoreset_mode_is_refused():
    with pytest.raises(ValueError, match="autoreset_mode"):
        CartPoleContinuousVectorEnv(2, autoreset_mode="same_step")
