"""Average cost of the power-control baselines against the optimum, for λ = 0.1 … 0.6.

For each arrival rate the script builds ``fuzzyrl/PowerControl-v0`` with its default parameters,
solves the discretised model by relative value iteration, picks the best constant power and the
best back-off heuristic by exact sweeps on the model (and the exact optimum over continuous powers,
the env's floor), then simulates the zero, best-constant,
heuristic and optimal policies in the env (``--steps`` slots from each of ``--seeds`` seeds; a seed
gives every policy the same arrivals and interference). It writes ``DIR/results.json`` and the
table ``DIR/results.md``::

    python examples/power_control_baselines.py --seeds 5 --out runs/power_control
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from envs.power_control import (
    PowerControlEnv,
    best_constant_power,
    best_hump_backoff,
    constant_power_table,
    hump_backoff_table,
    simulate_average_cost,
    table_policy,
)

POLICIES = ("zero", "best_constant", "heuristic", "optimal")


def evaluate_rate(rate: float, seeds: int, steps: int) -> dict[str, float]:
    """Exact and simulated average costs of the four policies at arrival rate ``rate``."""
    env = PowerControlEnv(arrival_rate=rate, max_episode_steps=steps)
    model = env.model()
    power, _ = best_constant_power(model)
    urgency, _ = best_hump_backoff(model, env.max_power)
    optimum = env.optimal_policy()
    tables = {
        "zero": constant_power_table(model, 0.0),
        "best_constant": constant_power_table(model, power),
        "heuristic": hump_backoff_table(model, urgency, env.max_power),
        "optimal": optimum.policy,
    }
    row: dict[str, float] = {
        "best_constant_power": power,
        "heuristic_urgency": urgency,
        "continuous_floor_exact": env.optimal_policy(continuous=True).average_cost,
    }
    for name, table in tables.items():
        policy = table_policy(table, env.interference_levels)
        runs = [simulate_average_cost(env, policy, steps, seed) for seed in range(seeds)]
        row[f"{name}_cost"] = float(np.mean(runs))
        row[f"{name}_se"] = float(np.std(runs, ddof=1) / np.sqrt(seeds)) if seeds > 1 else 0.0
        row[f"{name}_exact"] = model.policy_cost(table)
    return row


def markdown(rates: list[float], rows: list[dict[str, float]], seeds: int, steps: int) -> str:
    """The results as a markdown table (simulated mean ± s.e., exact model value below)."""
    lines = [
        f"Average cost per slot, {steps} simulated slots, mean ± s.e. over {seeds} seeds "
        "(exact model value in brackets).",
        "",
        "| λ | zero | best constant (power) | heuristic (urgency) | optimal (RVI) "
        "| continuous floor | optimal / heuristic |",
        "|---|---|---|---|---|---|---|",
    ]
    for rate, row in zip(rates, rows, strict=True):
        cells = [
            f"{row[f'{name}_cost']:.4f} ± {row[f'{name}_se']:.4f} [{row[f'{name}_exact']:.4f}]"
            for name in POLICIES
        ]
        cells[1] += f" (p = {row['best_constant_power']:.2f})"
        cells[2] += f" (u = {row['heuristic_urgency']:.2f})"
        ratio = row["optimal_exact"] / row["heuristic_exact"]
        cells.append(f"[{row['continuous_floor_exact']:.4f}]")
        lines.append(f"| {rate:.1f} | " + " | ".join(cells) + f" | {ratio:.3f} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, run every rate, write the JSON and markdown results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--rates", type=float, nargs="+", default=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    parser.add_argument("--out", type=Path, default=Path("runs/power_control"))
    args = parser.parse_args(argv)

    rows = [evaluate_rate(rate, args.seeds, args.steps) for rate in args.rates]
    results: dict[str, object] = {"rates": args.rates, "seeds": args.seeds, "steps": args.steps}
    for key in rows[0]:
        results[key] = [row[key] for row in rows]
    results["env_defaults"] = {
        key: value
        for key, value in vars(PowerControlEnv()).items()
        if not key.startswith("_") and isinstance(value, int | float | tuple)
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    table = markdown(args.rates, rows, args.seeds, args.steps)
    (args.out / "results.md").write_text(table)
    print(table)


if __name__ == "__main__":
    main()
