"""Random and greedy baselines of the tileworld and sensor-allocation envs.

Each baseline plays one full episode from each of ``--seeds`` seeds (tileworld: 1 100 steps with
sensory radius 5 and unlimited; sensor allocation: 200 steps) with every agent following it; the
score of an episode is the team's summed reward per step. Writes ``DIR/results.json`` (mean and
95 % t-interval over the seeds, per team and per agent) and the table ``DIR/results.md``::

    python examples/env_baselines.py --seeds 10 --out runs/env_baselines
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pettingzoo import ParallelEnv
from scipy import stats

from envs import sensor_allocation_v0, tileworld_v0
from envs.baselines import (
    AgentPolicy,
    random_policy,
    sensor_greedy,
    team_reward_per_step,
    tileworld_greedy,
)

SETTINGS: dict[str, tuple[Callable[[], ParallelEnv], AgentPolicy | None]] = {
    "tileworld (radius 5) random": (lambda: tileworld_v0.parallel_env(radius=5.0), None),
    "tileworld (radius 5) greedy": (
        lambda: tileworld_v0.parallel_env(radius=5.0),
        tileworld_greedy,
    ),
    "tileworld (unlimited) random": (lambda: tileworld_v0.parallel_env(radius=None), None),
    "tileworld (unlimited) greedy": (
        lambda: tileworld_v0.parallel_env(radius=None),
        tileworld_greedy,
    ),
    "sensor allocation random": (sensor_allocation_v0.parallel_env, None),
    "sensor allocation greedy": (sensor_allocation_v0.parallel_env, sensor_greedy),
}


def summarise(scores: list[float]) -> dict[str, float]:
    """Mean and half-width of the 95 % Student-t confidence interval."""
    n = len(scores)
    half = stats.t.ppf(0.975, n - 1) * np.std(scores, ddof=1) / np.sqrt(n) if n > 1 else 0.0
    return {"mean": float(np.mean(scores)), "ci95": float(half)}


def run(seeds: int) -> dict[str, dict[str, object]]:
    """Score every setting over ``seeds`` seeds."""
    results: dict[str, dict[str, object]] = {}
    for name, (make, greedy) in SETTINGS.items():
        env = make()
        policy = greedy or random_policy(env.action_space(env.possible_agents[0]))
        team = [team_reward_per_step(env, policy, seed) for seed in range(seeds)]
        n_agents = len(env.possible_agents)
        results[name] = {
            "team": summarise(team),
            "per_agent": summarise([score / n_agents for score in team]),
            "scores": team,
        }
    return results


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, run the baselines, write the JSON and markdown results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--out", type=Path, default=Path("runs/env_baselines"))
    args = parser.parse_args(argv)

    results = run(args.seeds)
    lines = [
        f"Reward per step, mean ± 95 % CI over {args.seeds} seeds (one episode each).",
        "",
        "| env / baseline | team | per agent |",
        "|---|---|---|",
    ]
    for name, entry in results.items():
        team, agent = entry["team"], entry["per_agent"]
        lines.append(
            f"| {name} | {team['mean']:.4f} ± {team['ci95']:.4f} "
            f"| {agent['mean']:.4f} ± {agent['ci95']:.4f} |"
        )
    table = "\n".join(lines) + "\n"
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps({"seeds": args.seeds, **results}, indent=2))
    (args.out / "results.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
