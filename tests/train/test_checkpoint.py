"""Saving and loading agents: exact resumption, atomic checkpoints."""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers the fuzzyrl/* ids
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents import GARIC, GARICConfig, load_learner
from fuzzyrl.agents.garic import detune
from fuzzyrl.io import atomic
from fuzzyrl.train.callbacks import CheckpointCallback
from fuzzyrl.train.loop import learn

CONFIG = GARICConfig(
    observation=("x", "x_dot", "theta", "theta_dot"), aen_inputs="strengths", trace_decay=0.8
)


def _env() -> gym.Env:
    return gym.make("fuzzyrl/CartPoleContinuous-v0", max_episode_steps=300)


def _agent(seed: int = 3) -> GARIC:
    env = _env()
    rb = detune(load_rulebase(rulebase_path("cartpole_garic")), seed)
    return GARIC(rb, env.observation_space, env.action_space, seed=seed, config=CONFIG)


def _rows(records) -> list[dict]:
    return [r.row() for r in records]


def test_save_load_mid_run_continues_exactly_as_an_uninterrupted_run(tmp_path: Path) -> None:
    whole = _agent()
    reference = learn(whole, _env(), total_episodes=8, progress_bar=False)
    first = _agent()
    part1 = learn(first, _env(), total_episodes=4, progress_bar=False)
    first.save(tmp_path / "mid.zip")
    resumed = load_learner(tmp_path / "mid.zip")
    assert isinstance(resumed, GARIC) and resumed.num_episodes == 4
    part2 = learn(resumed, _env(), total_episodes=4, progress_bar=False)
    assert _rows(part1) + _rows(part2) == _rows(reference)
    assert sum(r.length for r in reference) > 8 * 10  # the runs did learn something
    np.testing.assert_array_equal(resumed.fis.params, whole.fis.params)
    np.testing.assert_array_equal(resumed.aen_a, whole.aen_a)
    assert resumed.rng.bit_generator.state == whole.rng.bit_generator.state
    assert not np.array_equal(whole.fis.params, whole.fis.initial_params)


def test_saved_agent_keeps_config_and_rulebase(tmp_path: Path) -> None:
    agent = _agent()
    learn(agent, _env(), total_episodes=2, progress_bar=False)
    agent.save(tmp_path / "a.zip")
    loaded = GARIC.load(tmp_path / "a.zip")
    assert loaded.config == agent.config
    assert loaded.rulebase() == agent.rulebase()
    with zipfile.ZipFile(tmp_path / "a.zip") as zf:
        assert set(zf.namelist()) == {"meta.json", "arrays.npz", "rulebase.yaml"}


def test_an_interrupted_save_leaves_the_previous_checkpoint_intact(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    agent = _agent()
    learn(agent, _env(), total_episodes=2, progress_bar=False)
    path = tmp_path / "ckpt.zip"
    agent.save(path)
    before = path.read_bytes()
    params_before = agent.fis.params.copy()
    learn(agent, _env(), total_episodes=2, progress_bar=False)

    def killed(fd: int) -> None:  # the process dies after writing, before the rename
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "fsync", killed)
    with pytest.raises(KeyboardInterrupt):
        agent.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["ckpt.zip"]  # no temporary left behind
    loaded = load_learner(path)
    np.testing.assert_array_equal(loaded.fis.params, params_before)
    # a stray temporary of a hard kill (no cleanup) does not disturb loading either
    (tmp_path / ".ckpt.zip.abc.tmp").write_bytes(b"PK\x03\x04 half a zip")
    assert load_learner(path).num_episodes == 2


def test_atomic_write_replaces_whole_files(tmp_path: Path) -> None:
    path = atomic.atomic_write(tmp_path / "sub" / "f.txt", "one")
    atomic.atomic_write(path, b"two")
    assert path.read_text() == "two" and os.listdir(path.parent) == ["f.txt"]


def test_checkpoint_callback_saves_every_n_episodes_and_last_resumes(tmp_path: Path) -> None:
    agent = _agent()
    cb = CheckpointCallback(tmp_path / "ck", every_episodes=2, keep=2)
    reference = learn(agent, _env(), total_episodes=6, progress_bar=False, callback=cb)
    names = sorted(p.name for p in (tmp_path / "ck").iterdir())
    assert names == ["agent_ep000004.zip", "agent_ep000006.zip", "last.zip"]
    from_ckpt = load_learner(tmp_path / "ck" / "agent_ep000004.zip")
    tail = learn(from_ckpt, _env(), total_episodes=2, progress_bar=False)
    assert _rows(tail) == _rows(reference[4:])
    with pytest.raises(ValueError, match="exactly one"):
        CheckpointCallback(tmp_path, every_episodes=2, every_steps=3)
