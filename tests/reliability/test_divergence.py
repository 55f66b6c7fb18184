"""Finite or loud: a GARIC run whose learning rate is NaN is refused before it starts, one whose
rate is 1e300 stops with an error naming the step and the parameter block, and neither is ever
counted a success — not by ``train``, ``evaluate``, ``sweep`` or a summary."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fuzzyrl import load_rulebase
from fuzzyrl.agents import GARIC, GARICConfig
from fuzzyrl.errors import DivergedError
from fuzzyrl.train.experiment import make_env
from fuzzyrl.train.loop import learn
from tests.reliability.conftest import ROOT, assert_error, run_cli

RULEBASE = ROOT / "rulebases" / "cartpole_garic.yaml"


def _experiment(tmp_path: Path, learning_rate: str, extra: str = "") -> Path:
    path = tmp_path / "garic.yaml"
    path.write_text(
        "env: fuzzyrl/CartPoleContinuous-v0\n"
        "env_kwargs: {max_episode_steps: 200}\n"
        "agent: garic\n"
        f"rulebase: {RULEBASE}\n"
        "config:\n"
        "  observation: [x, x_dot, theta, theta_dot]\n"
        f"  learning_rate: {learning_rate}\n"
        "seeds: 2\n"
        "max_trials: 12\n"
        "stop: {key: truncated, threshold: 1}\n" + extra,
        encoding="utf-8",
    )
    return path


@pytest.mark.parametrize("value", [".nan", ".NaN", "-.inf", ".inf", "-1.0"])
def test_a_nan_or_negative_learning_rate_is_refused_before_training(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], value: str
) -> None:
    path = _experiment(tmp_path, value)
    status, out = run_cli(["train", path, "--out", tmp_path / "run", "--no-progress"], capsys)
    fragment = "must be ≥ 0" if value == "-1.0" else "must be a finite number"
    assert_error(status, out, f"GARICConfig.learning_rate {fragment}", where=f"{path}:7")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("checkpoints", ["", "checkpoint_every: {episodes: 1}\n"])
def test_a_learning_rate_of_1e300_stops_the_run_with_an_error_and_no_summary(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], checkpoints: str
) -> None:
    path = _experiment(tmp_path, "1.0e+300", checkpoints)
    run = tmp_path / "run"
    status, out = run_cli(["train", path, "--out", run, "--no-progress"], capsys)
    assert_error(status, out, "agent 'garic' seed 0 diverged: at step ", where=str(path))
    assert "'params' (" in out and "theta." in out  # the block and its first bad parameter
    assert "balanced" not in out
    assert not (run / "summary.json").exists()
    assert not (run / "seed_0" / "agent.zip").exists()
    assert not (run / "seed_0" / "tuned.yaml").exists()
    assert not list(run.glob("seed_0/checkpoints/*.zip")) or checkpoints
    for ckpt in run.glob("seed_0/checkpoints/*.zip"):  # every checkpoint written is finite
        from fuzzyrl.agents import load_learner

        load_learner(ckpt)
    status, out = run_cli(["evaluate", run], capsys)
    assert_error(status, out, "not a run folder (no summary.json")


def test_learn_raises_naming_the_step_and_block() -> None:
    env = make_env("fuzzyrl/CartPoleContinuous-v0", {"max_episode_steps": 200})
    config = GARICConfig(learning_rate=1e300, observation=("x", "x_dot", "theta", "theta_dot"))
    agent = GARIC(load_rulebase(RULEBASE), env.observation_space, env.action_space, config=config)
    with pytest.raises(DivergedError, match=r"diverged: at step \d+ \(episode \d+\).*'params'"):
        learn(agent, env, total_episodes=12, progress_bar=False)


def test_a_diverged_trial_fails_and_no_sweep_summary_counts_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _experiment(tmp_path, "0.3")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        "experiment: garic.yaml\nparameters:\n  config.learning_rate: [1.0e+300]\n"
        f"seeds: [0]\nworkers: 1\nout: {tmp_path / 'sweep_out'}\n",
        encoding="utf-8",
    )
    status, out = run_cli(["sweep", sweep], capsys)
    assert status == 1, out
    assert "FAILED: DivergedError: agent 'garic' seed 0 diverged" in out
    trials = tmp_path / "sweep_out" / "trials.csv"
    assert not trials.exists() or len(trials.read_text().strip().splitlines()) <= 1  # a header
    assert not list((tmp_path / "sweep_out" / "trials").glob("*/result.json"))


def test_a_finite_run_is_still_a_success(tmp_path: Path) -> None:
    env = make_env("fuzzyrl/CartPoleContinuous-v0", {"max_episode_steps": 50})
    config = GARICConfig(observation=("x", "x_dot", "theta", "theta_dot"))
    agent = GARIC(load_rulebase(RULEBASE), env.observation_space, env.action_space, config=config)
    records = learn(agent, env, total_episodes=3, progress_bar=False)
    assert len(records) == 3 and all(math.isfinite(r.ret) for r in records)
    assert json.dumps(agent.config.to_dict())


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.complex64])
@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
def test_a_non_finite_entry_is_refused_in_any_float_precision(dtype: type, bad: float) -> None:
    """A deep learner's float32 weights: inf must not pass for finite (1e150 is inf in float32)."""
    from fuzzyrl.agents.random_policy import RandomLearner

    env = make_env("fuzzyrl/CartPoleContinuous-v0", {})
    agent = RandomLearner(env.observation_space, env.action_space)
    weights = np.zeros(4, dtype=dtype)
    agent._arrays = lambda: {"weights": weights}  # type: ignore[method-assign]
    agent.check_finite()  # zeros are finite, and no overflow warning is raised
    weights[2] = bad
    with pytest.raises(DivergedError, match=r"'weights' \(1 of 4 not finite, first \[2\]"):
        agent.check_finite()
