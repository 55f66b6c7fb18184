"""FQL on Gymnasium's MountainCarContinuous-v0.

For every seed: FQL (Jouffe 1998; rulebase ``fql_mountaincar``: a grid partition of position and
velocity, full thrust left or right as the two candidates of every rule, the applied force their
strength-weighted sum) learns for ``--episodes`` episodes; the score of the seed is the mean
return of ``--eval`` greedy episodes afterwards (the env's rewards: -0.1 a² a step, +100 at the
flag; "solved" in Gymnasium's leaderboard sense is 90).

Writes ``--out/results.json``::

    {"final_return": [float per seed], "training_returns_last_20": [...], "settings": {...}}

and ``--out/rulebases/fql_seed{N}.yaml``, each seed's learned rulebase::

    python examples/fql_mountaincar.py --seeds 10 --out runs/fql_mountaincar
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from fuzzyrl import dump_rulebase, load_rulebase, rulebase_path
from fuzzyrl.agents.fql import FQL, FQLConfig
from fuzzyrl.train.evaluation import evaluate_policy
from fuzzyrl.train.loop import learn

#: FQL's settings for this task (ours). Optimistic initial values (q = 50, above the discounted
#: value of the +100 at the flag from any start) drive the exploration: every candidate looks
#: better than it is until tried, so no random exploration is added.
CONFIG = FQLConfig(discount=0.99, learning_rate=0.1, trace_decay=0.9, epsilon=0.0, q_init=50.0)


def run_seed(seed: int, episodes: int, n_eval: int, out: Path) -> tuple[float, float]:
    """Train one seed; its mean greedy return and its mean return of the last 20 episodes."""
    env = gym.make("MountainCarContinuous-v0")
    agent = FQL(
        load_rulebase(rulebase_path("fql_mountaincar")),
        env.observation_space,
        env.action_space,
        seed=seed,
        config=CONFIG,
    )
    records = learn(agent, env, total_episodes=episodes, progress_bar=False)
    (out / "rulebases").mkdir(parents=True, exist_ok=True)
    dump_rulebase(agent.rulebase(), str(out / "rulebases" / f"fql_seed{seed}.yaml"))
    returns, _ = evaluate_policy(agent, env, n_episodes=n_eval)
    return float(np.mean(returns)), float(np.mean([r.ret for r in records[-20:]]))


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 … N-1")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--episodes", type=int, default=100, help="training episodes a seed")
    parser.add_argument("--eval", type=int, default=100, help="greedy evaluation episodes")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results: dict[str, Any] = {"final_return": [], "training_returns_last_20": []}
    results["settings"] = {"episodes": args.episodes, "eval": args.eval, "fql": asdict(CONFIG)}
    for seed in range(args.seeds):
        final, last = run_seed(seed, args.episodes, args.eval, args.out)
        results["final_return"].append(round(final, 3))
        results["training_returns_last_20"].append(round(last, 3))
        print(f"seed {seed}: final return {final:.2f} (last 20 training episodes {last:.2f})")
        (args.out / "results.json").write_text(json.dumps(results, indent=1))
    return results


if __name__ == "__main__":
    main()
