"""Registration of the Gymnasium ids on import and through the ``gymnasium.envs`` entry point."""

from __future__ import annotations

import warnings
from importlib.metadata import entry_points

import gymnasium as gym
import pytest

import envs
from envs.cartpole_continuous import CartPoleContinuousEnv
from envs.power_control import PowerControlEnv


def test_import_registers_the_ids() -> None:
    cartpole, power = "fuzzyrl/CartPoleContinuous-v0", "fuzzyrl/PowerControl-v0"
    assert {cartpole, power} <= set(envs.ENV_IDS)
    assert isinstance(gym.make(cartpole).unwrapped, CartPoleContinuousEnv)
    assert isinstance(gym.make(power, arrival_rate=0.2).unwrapped, PowerControlEnv)
    assert gym.spec(cartpole).vector_entry_point is not None


def test_registering_again_neither_warns_nor_fails() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        envs.register_envs()
        envs.register_envs()
    assert set(envs.ENV_IDS) <= set(gym.registry)


def test_entry_point_is_register_envs() -> None:
    found = [ep for ep in entry_points(group="gymnasium.envs") if ep.name == "fuzzyrl"]
    if not found:
        pytest.skip("the distribution is not installed")
    assert found[0].load() is envs.register_envs
