"""The generic episode loop: Gymnasium's episode ends, budgets, callbacks, metrics, curves."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import envs  # noqa: F401 - registers the fuzzyrl/* ids
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents.base import RulebaseLearner
from fuzzyrl.train.callbacks import CSVLogger, StopOnThreshold
from fuzzyrl.train.evaluation import EvalCallback, evaluate_policy
from fuzzyrl.train.loop import learn
from fuzzyrl.train.records import episode_seed


class CountdownEnv(gym.Env):
    """Observation = steps left; terminates at ``fail_at`` if given, truncates at ``horizon``."""

    def __init__(self, horizon: int = 5, fail_at: int | None = None):
        self.observation_space = spaces.Box(-np.inf, np.inf, (4,), np.float32)
        self.action_space = spaces.Box(-10.0, 10.0, (1,), np.float32)
        self.horizon, self.fail_at = horizon, fail_at
        self.seeds: list[int | None] = []

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.seeds.append(seed)
        self.t = 0
        return np.zeros(4, np.float32), {}

    def step(self, action):
        self.t += 1
        terminated = self.fail_at is not None and self.t >= self.fail_at
        truncated = self.t >= self.horizon
        return np.full(4, self.t, np.float32), 1.0, terminated, truncated, {"failure": terminated}


class Recorder(RulebaseLearner):
    """Records every hook call; acts with a constant force."""

    name = "recorder"

    def _setup(self) -> None:
        self.calls: list[tuple[Any, ...]] = []

    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self.calls.append(("start",))

    def act(self, obs: Any) -> np.ndarray:
        return np.array([self.rng.uniform(-1, 1)], np.float32)

    def observe(self, obs, action, reward, next_obs, terminated, truncated, info) -> None:
        self.calls.append(("observe", bool(terminated), bool(truncated)))

    def on_episode_end(self, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
        self.calls.append(("end", terminated, truncated))

    def predict(self, obs: Any, deterministic: bool = True) -> np.ndarray:
        return np.zeros(1, np.float32)


@pytest.fixture(scope="module")
def rulebase():
    return load_rulebase(rulebase_path("cartpole_garic"))


def _agent(rulebase, env: gym.Env, seed: int = 0) -> Recorder:
    return Recorder(rulebase, env.observation_space, env.action_space, seed=seed)


def test_truncation_and_termination_reach_the_agent_as_gymnasium_defines_them(rulebase) -> None:
    env = CountdownEnv(horizon=3)
    agent = _agent(rulebase, env)
    records = learn(agent, env, total_episodes=1, progress_bar=False)
    assert agent.calls == [
        ("start",),
        ("observe", False, False),
        ("observe", False, False),
        ("observe", False, True),
        ("end", False, True),
    ]
    assert (records[0].terminated, records[0].truncated, records[0].failure) == (False, True, False)
    env = CountdownEnv(horizon=3, fail_at=2)
    agent = _agent(rulebase, env)
    (rec,) = learn(agent, env, total_episodes=1, progress_bar=False)
    assert agent.calls[-2:] == [("observe", True, False), ("end", True, False)]
    assert (rec.length, rec.terminated, rec.failure, rec.budget) == (2, True, True, False)


def test_a_step_budget_cuts_the_last_episode_and_marks_it(rulebase) -> None:
    env = CountdownEnv(horizon=4)
    agent = _agent(rulebase, env)
    records = learn(agent, env, total_steps=10, progress_bar=False)
    assert [r.length for r in records] == [4, 4, 2]
    assert [r.budget for r in records] == [False, False, True]
    assert records[-1].truncated and agent.num_timesteps == 10 and agent.num_episodes == 3
    # the counters continue: a second call runs 3 more steps
    more = learn(agent, env, total_steps=3, progress_bar=False)
    assert more[0].episode == 3 and agent.num_timesteps == 13


def test_each_episode_is_reset_with_its_own_seed(rulebase) -> None:
    env = CountdownEnv(horizon=2)
    agent = _agent(rulebase, env, seed=7)
    learn(agent, env, total_episodes=3, progress_bar=False)
    assert env.seeds == [episode_seed(7, k) for k in range(3)]
    assert len(set(env.seeds)) == 3 and episode_seed(7, 0) != episode_seed(7, 0, stream=1)


def test_a_callback_returning_false_or_a_threshold_stops_training(rulebase) -> None:
    env = CountdownEnv(horizon=3)
    agent = _agent(rulebase, env)
    seen = []
    records = learn(
        agent,
        env,
        total_episodes=10,
        progress_bar=False,
        callback=lambda state, rec: seen.append(rec.episode) or rec.episode < 2,
    )
    assert len(records) == 3 and seen == [0, 1, 2]
    stop = StopOnThreshold(1, key="truncated")
    records = learn(agent, env, total_episodes=10, progress_bar=False, callback=[stop])
    assert len(records) == 1 and stop.reached_at == 3


def test_metrics_csv_has_a_row_an_episode_and_keeps_earlier_rows_on_resume(
    rulebase, tmp_path: Path
) -> None:
    env = CountdownEnv(horizon=3, fail_at=2)
    agent = _agent(rulebase, env)
    path = tmp_path / "metrics.csv"
    learn(agent, env, total_episodes=2, progress_bar=False, callback=CSVLogger(path))
    learn(agent, env, total_episodes=2, progress_bar=False, callback=CSVLogger(path))
    rows = list(csv.DictReader(path.open()))
    assert [int(r["episode"]) for r in rows] == [0, 1, 2, 3]
    assert [int(r["steps"]) for r in rows] == [2, 4, 6, 8]
    assert {r["failure"] for r in rows} == {"1"} and {r["length"] for r in rows} == {"2"}


def test_eval_callback_runs_the_deterministic_policy_periodically(rulebase) -> None:
    env = CountdownEnv(horizon=3)
    agent = _agent(rulebase, env)
    cb = EvalCallback(CountdownEnv(horizon=5), every_episodes=2, n_episodes=2)
    learn(agent, env, total_episodes=5, progress_bar=False, callback=cb)
    assert [r["episode"] for r in cb.results] == [2, 4]
    assert {r["mean_length"] for r in cb.results} == {5.0}
    returns, lengths = evaluate_policy(agent, CountdownEnv(horizon=9), n_episodes=2, max_steps=4)
    assert lengths == [4, 4] and returns == [4.0, 4.0]


def test_progress_bar_shows_steps_return_length_and_speed(rulebase, capsys) -> None:
    env = gym.make("fuzzyrl/CartPoleContinuous-v0")
    agent = _agent(rulebase, env)
    learn(agent, env, total_episodes=2, progress_bar=True, description="demo")
    err = capsys.readouterr().err
    for word in ("demo", "2/2", "steps=", "ep_return=", "ep_len=", "steps_per_s="):
        assert word in err
