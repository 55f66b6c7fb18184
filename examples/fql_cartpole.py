"""FQL on Gymnasium's CartPole-v1, beside tabular Q-learning on a discretised cart-pole.

For every seed: FQL (Jouffe 1998; rulebase ``fql_cartpole``: a grid partition of the observation,
two candidate pushes a rule) learns for up to ``--episodes`` episodes; the score is the number of
episodes after which the average return of the last 100 episodes first reaches 475 (null if it
never does). Tabular Q-learning on a uniform grid of the observation runs the same protocol with
the same seeds. Training of a seed stops when it reaches the level. ``--learners`` runs only some
of the two (e.g. in two processes writing to the same ``--out``: each updates its own keys).

Writes ``--out/results.json``::

    {"episodes_to_475": [int or null per seed],
     "tabular_q_episodes_to_475": [int or null per seed],
     "settings": {...}, "best_100_average": {...}}

and ``--out/rulebases/fql_seed{N}.yaml``, each seed's learned rulebase::

    python examples/fql_cartpole.py --seeds 10 --out runs/fql_cartpole
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from fuzzyrl import dump_rulebase, load_rulebase, rulebase_path
from fuzzyrl.agents.discretize import UniformDiscretizer
from fuzzyrl.agents.fql import FQL, FQLConfig
from fuzzyrl.agents.tabular_q import QLearning, TabularConfig
from fuzzyrl.train.loop import learn

THRESHOLD = 475.0
WINDOW = 100

#: FQL's settings for this task (ours: Jouffe gives none for CartPole-v1). Optimistic initial
#: values (the return of a never-ending episode, 1 / (1 - γ)) make every candidate get tried.
FQL_CONFIG = FQLConfig(
    discount=0.99, learning_rate=0.05, trace_decay=0.9, epsilon=0.0, q_init=100.0
)
#: the tabular baseline: same γ, optimistic start and exploration; a 3 x 3 x 6 x 6 grid (ours).
TABULAR_CONFIG = TabularConfig(discount=0.99, learning_rate=0.1, epsilon=0.0, q_init=100.0)
TABULAR_BINS = (3, 3, 6, 6)
TABULAR_LOW = (-2.4, -2.0, -0.21, -2.0)
TABULAR_HIGH = (2.4, 2.0, 0.21, 2.0)


class Threshold:
    """Episode callback: stops training once the moving average of returns reaches the level."""

    def __init__(self, level: float = THRESHOLD, window: int = WINDOW) -> None:
        self.level, self.window = level, window
        self.returns: list[float] = []
        self.reached: int | None = None

    def __call__(self, state: Any, record: Any) -> bool:
        self.returns.append(record.ret)
        if len(self.returns) >= self.window:
            if np.mean(self.returns[-self.window :]) >= self.level:
                self.reached = len(self.returns)
                return False
        return True

    @property
    def best_average(self) -> float:
        r = np.asarray(self.returns)
        if len(r) < self.window:
            return float(r.mean()) if len(r) else 0.0
        return float(np.convolve(r, np.ones(self.window) / self.window, "valid").max())


def run_fql(seed: int, episodes: int, out: Path) -> Threshold:
    env = gym.make("CartPole-v1")
    agent = FQL(
        load_rulebase(rulebase_path("fql_cartpole")),
        env.observation_space,
        env.action_space,
        seed=seed,
        config=FQL_CONFIG,
    )
    stop = Threshold()
    learn(agent, env, total_episodes=episodes, progress_bar=False, callback=stop)
    (out / "rulebases").mkdir(parents=True, exist_ok=True)
    dump_rulebase(agent.rulebase(), str(out / "rulebases" / f"fql_seed{seed}.yaml"))
    return stop


def run_tabular(seed: int, episodes: int, out: Path) -> Threshold:
    env = gym.make("CartPole-v1")
    grid = UniformDiscretizer(TABULAR_LOW, TABULAR_HIGH, TABULAR_BINS)
    agent = QLearning(
        env.observation_space,
        env.action_space,
        seed=seed,
        config=TABULAR_CONFIG,
        discretizer=grid,
    )
    stop = Threshold()
    learn(agent, env, total_episodes=episodes, callback=stop)
    return stop


#: learner name → how a seed runs, and its key in results.json.
LEARNERS: dict[str, Callable[[int, int, Path], Threshold]] = {
    "fql": run_fql,
    "tabular_q": run_tabular,
}
KEYS = {"fql": "episodes_to_475", "tabular_q": "tabular_q_episodes_to_475"}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 … N-1")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--episodes", type=int, default=2000, help="episode budget a seed")
    parser.add_argument("--learners", nargs="+", choices=sorted(LEARNERS), default=sorted(LEARNERS))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    learners = {KEYS[name]: LEARNERS[name] for name in args.learners}
    results: dict[str, Any] = {key: [] for key in learners}
    best: dict[str, list[float]] = {key: [] for key in learners}
    for seed in range(args.seeds):
        for key, run in learners.items():
            stop = run(seed, args.episodes, args.out)
            results[key].append(stop.reached)
            best[key].append(round(stop.best_average, 1))
            print(f"seed {seed} {key}: {stop.reached} (best {WINDOW}-average {best[key][-1]})")
            _write(args.out, results, best, args)
    return results


def _write(out: Path, results: dict, best: dict, args: argparse.Namespace) -> None:
    """Update ``results.json`` with the keys of the learners run here (others are kept)."""
    path = out / "results.json"
    doc = json.loads(path.read_text()) if path.exists() else {}
    doc.update(results)
    doc.setdefault("best_100_average", {}).update(best)
    doc["settings"] = {
        "episodes": args.episodes,
        "threshold": THRESHOLD,
        "window": WINDOW,
        "fql": asdict(FQL_CONFIG),
        "tabular_q": {**asdict(TABULAR_CONFIG), "bins": TABULAR_BINS},
    }
    path.write_text(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
