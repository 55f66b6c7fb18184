"""GARIC's cost a step on the cart-pole, and end-to-end training speed beside a random policy.

    python benchmarks/bench_training.py [--steps 20000] [--repeats 5]

* **act + learn**: the time of ``agent.act(obs)`` plus ``agent.observe(...)`` a step (the ASN
  forward pass and its analytic gradient, the SAM draw, the AEN evaluation and both networks'
  updates) with the configuration of ``examples/garic_cartpole.yaml`` (the README's job), the
  env's own step excluded; target ≤ 100 µs. Wall-clock and CPU (process) time are
  both reported: on a shared machine the CPU time is the steadier of the two.
* **end to end**: env steps per second of :func:`fuzzyrl.train.loop.learn` (no progress bar) with
  GARIC learning, beside the same loop driving a random policy (uniform forces), and beside a
  bare ``env.step`` loop.

The numbers are the median over ``--repeats`` runs. Not a test: timings belong here.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs  # noqa: F401 - registers the fuzzyrl/* ids
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents import GARIC, GARICConfig
from fuzzyrl.agents.base import RulebaseLearner
from fuzzyrl.train.experiment import load_experiment
from fuzzyrl.train.loop import learn

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "garic_cartpole.yaml"


class RandomPolicy(RulebaseLearner):
    """Uniform forces; learns nothing (the loop's and env's own cost)."""

    name = "random"

    def act(self, obs: Any) -> np.ndarray:
        return self.rng.uniform(self.action_space.low, self.action_space.high)

    def observe(self, *args: Any) -> None:
        return None

    def predict(self, obs: Any, deterministic: bool = True) -> np.ndarray:
        return self.act(obs)


def _env(horizon: int) -> gym.Env:
    return gym.make("fuzzyrl/CartPoleContinuous-v0", max_episode_steps=horizon)


def _garic(env: gym.Env, config: GARICConfig) -> GARIC:
    rb = load_rulebase(rulebase_path("cartpole_garic"))
    return GARIC(rb, env.observation_space, env.action_space, seed=0, config=config)


def act_learn(steps: int, config: GARICConfig) -> tuple[float, float]:
    """µs a step of act + observe (wall, CPU), the env step excluded.

    A trajectory of ``steps`` transitions is recorded first (GARIC acting and learning); a fresh
    agent then acts and learns along it, timed as a whole (no timer calls inside the loop).
    """
    env = _env(steps + 1)
    recorder = _garic(env, config)
    obs, info = env.reset(seed=0)
    trajectory = []
    for _ in range(steps):
        action = recorder.act(obs)
        nxt, reward, terminated, truncated, info = env.step(action)
        recorder.observe(obs, action, reward, nxt, terminated, truncated, info)
        trajectory.append((obs, reward, nxt, terminated, truncated, info))
        obs = nxt
        if terminated or truncated:
            recorder.on_episode_end(terminated, truncated, info)
            obs, info = env.reset()
    agent = _garic(env, config)
    wall, cpu = time.perf_counter(), time.process_time()
    for obs, reward, nxt, terminated, truncated, info in trajectory:
        action = agent.act(obs)
        agent.observe(obs, action, reward, nxt, terminated, truncated, info)
        if terminated or truncated:
            agent.on_episode_end(terminated, truncated, info)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return 1e6 * wall / steps, 1e6 * cpu / steps


def end_to_end(agent_factory: Any, steps: int) -> float:
    """Env steps a second of the training loop."""
    env = _env(100_000)
    agent = agent_factory(env)
    start = time.perf_counter()
    learn(agent, env, total_steps=steps, progress_bar=False)
    return steps / (time.perf_counter() - start)


def bare_env(steps: int) -> float:
    env = _env(100_000)
    env.reset(seed=0)
    action = np.zeros(1, np.float32)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    config = GARICConfig.from_dict(load_experiment(EXAMPLE).config)  # the README job's GARIC
    timings = [act_learn(args.steps, config) for _ in range(args.repeats)]
    wall = statistics.median(t[0] for t in timings)
    cpu = statistics.median(t[1] for t in timings)
    print(f"GARIC act + learn: {wall:.1f} µs a step wall, {cpu:.1f} µs CPU (target ≤ 100 µs)")

    def garic(env: gym.Env) -> GARIC:
        return _garic(env, config)

    def random_policy(env: gym.Env) -> RandomPolicy:
        rb = load_rulebase(rulebase_path("cartpole_garic"))
        return RandomPolicy(rb, env.observation_space, env.action_space, seed=0)

    for label, fn in (
        ("GARIC (learning)", lambda: end_to_end(garic, args.steps)),
        ("random policy", lambda: end_to_end(random_policy, args.steps)),
        ("bare env.step", lambda: bare_env(args.steps)),
    ):
        rate = statistics.median(fn() for _ in range(args.repeats))
        print(f"end to end, {label}: {rate:,.0f} env steps/s")


if __name__ == "__main__":
    main()
