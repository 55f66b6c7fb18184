"""ACFRL on wireless transmitter power control (Vengerov & Berenji), against the exact optimum.

For every arrival rate λ, ``--seeds`` ACFRL agents (the shipped six-rule actor
``fuzzyrl/rulebases/power_control_actor.yaml``) are trained on ``fuzzyrl/PowerControl-v0``; each
learned deterministic policy ``a = clip(F(b, i))`` is evaluated over ``--eval-steps`` steps of the
env (evaluation seeds fixed, shared by every policy), beside three baselines evaluated the same
way: the optimal policy of the discretised model (relative value iteration — the env *is* that
model), the best constant power and the best hump-shaped back-off heuristic (both swept on the
exact model). The exact average cost of every policy on the model is reported too, and so is the
best six-rule policy found by direct search of p1..p6 on the exact model (Nelder–Mead): what the
actor's structure allows at best.

Writes to ``--out``:

* ``results.json`` — ``rates``, and means over seeds of ``acfrl_cost``, ``optimal_cost``,
  ``best_constant_cost``, ``heuristic_cost`` (simulated); the exact costs, the direct-search
  optimum, the per-seed numbers, the learned consequents and the run's settings;
* ``table.md`` — every policy's cost and its ratio to the optimum, per rate;
* ``learning_curves.png`` — exact cost of the deterministic actor during training (mean and range
  over seeds), the optimum as a line;
* ``power_surface.png`` — the learned power p(b, i) of seed 0 beside the optimal policy's;
* ``runs.jsonl`` — one line a finished run, as it finishes;
* ``power_control_actor_tuned.yaml`` — the actor learned at ``--tuned-rate`` (seed 0), also
  written to ``--tuned-rulebase`` when given.

Run::

    python examples/acfrl_power_control.py --seeds 5 --rates 0.1,0.2,0.3,0.4,0.5,0.6 \\
        --out runs/acfrl --jobs 2
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize

import envs  # noqa: F401  (registers fuzzyrl/PowerControl-v0)
from envs.power_control import (
    PowerControlEnv,
    PowerControlModel,
    best_constant_power,
    best_hump_backoff,
    constant_power_table,
    hump_backoff_table,
    simulate_average_cost,
    table_policy,
)
from fuzzyrl import dump_rulebase, load_rulebase, rulebase_path
from fuzzyrl.agents.acfrl import ACFRL, ACFRLConfig
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.fuzzy.model import RuleBase
from fuzzyrl.train.callbacks import Callback
from fuzzyrl.train.loop import learn

Array = np.ndarray

#: the evaluation seed of seed index k is EVAL_SEED + k, the same for every policy.
EVAL_SEED = 10_000


def state_inputs(model: PowerControlModel) -> Array:
    """Every state ``(b, i)`` of the model, [n_states, 2], in the model's order ``b * K + k``."""
    b, i = np.meshgrid(np.arange(model.buffer_size + 1), model.interference_levels, indexing="ij")
    return np.stack([b.ravel(), i.ravel()], axis=1).astype(np.float64)


def actor_table(agent: ACFRL, model: PowerControlModel) -> Array:
    """The agent's deterministic power in every state of the model, [buffer_size + 1, K]."""
    powers = [agent.predict(x, deterministic=True)[0] for x in state_inputs(model)]
    return np.asarray(powers, dtype=np.float64).reshape(model.buffer_size + 1, -1)


class ExactCostCurve(Callback):
    """Every ``every`` steps, the exact model cost of the agent's deterministic policy."""

    wants_steps = True

    def __init__(self, model: PowerControlModel, every: int) -> None:
        self.model = model
        self.every = every
        self.steps: list[int] = []
        self.costs: list[float] = []

    def on_step(self, state: Any) -> None:
        agent = state.agent
        if agent.num_timesteps % self.every == 0:
            self.steps.append(agent.num_timesteps)
            self.costs.append(self.model.policy_cost(actor_table(agent, self.model)))


def best_six_rule(rulebase: RuleBase, model: PowerControlModel, max_power: float) -> float:
    """Exact cost of the best consequents p1..p6 by direct search (labels as shipped)."""
    fis = CompiledFIS(rulebase)
    X = state_inputs(model)
    grad = fis.gradient(X)
    index = [
        fis.param_index(rulebase.outputs[0].name, t.name).start for t in rulebase.outputs[0].terms
    ]
    basis = grad.d_params[:, 0, index]  # F = basis @ p where a rule fires (wavg, constants)
    fired = grad.fired[:, 0]
    default = rulebase.outputs[0].default or 0.0
    shape = (model.buffer_size + 1, len(model.interference_levels))

    def cost(p: Array) -> float:
        F = np.where(fired, basis @ p, default)
        return model.policy_cost(np.clip(F, 0.0, max_power).reshape(shape))

    start = fis.params[index]
    result = minimize(
        cost, start, method="Nelder-Mead", options={"maxiter": 6000, "xatol": 1e-4, "fatol": 1e-9}
    )
    return float(result.fun)


@dataclass
class SeedRun:
    """One trained agent: its learned (averaged) consequents θ̄, curve and costs."""

    rate: float
    seed: int
    consequents: list[float]
    table: list[list[float]]
    curve_steps: list[int]
    curve_costs: list[float]
    exact_cost: float
    sim_cost: float
    seconds: float
    tuned_yaml: str = field(default="", repr=False)


def train_one(
    rate: float, seed: int, rulebase_file: str, steps: int, eval_steps: int, every: int
) -> SeedRun:
    """Train one ACFRL agent at arrival rate ``rate`` and evaluate it."""
    start = time.perf_counter()
    env = PowerControlEnv(arrival_rate=rate)
    model = env.model()
    agent = ACFRL(
        load_rulebase(rulebase_file),
        env.observation_space,
        env.action_space,
        seed=seed,
        config=ACFRLConfig(),
    )
    curve = ExactCostCurve(model, every)
    curve.steps.append(0)
    curve.costs.append(model.policy_cost(actor_table(agent, model)))
    learn(agent, env, total_steps=steps, progress_bar=False, callback=curve)
    table = actor_table(agent, model)
    sim = simulate_average_cost(
        PowerControlEnv(arrival_rate=rate),
        lambda obs: agent.predict(obs, deterministic=True),
        eval_steps,
        EVAL_SEED + seed,
    )
    return SeedRun(
        rate=rate,
        seed=seed,
        consequents=agent.actor_average.tolist(),
        table=table.tolist(),
        curve_steps=curve.steps,
        curve_costs=curve.costs,
        exact_cost=model.policy_cost(table),
        sim_cost=sim,
        seconds=time.perf_counter() - start,
        tuned_yaml=dump_rulebase(agent.rulebase()),
    )


def baselines(rate: float, seeds: int, eval_steps: int, rulebase: RuleBase) -> dict[str, Any]:
    """Exact and simulated costs of the optimum, best constant, best heuristic; direct search."""
    env = PowerControlEnv(arrival_rate=rate)
    model = env.model()
    levels = model.interference_levels
    optimum = model.optimal_policy()
    power, const_exact = best_constant_power(model)
    urgency, hump_exact = best_hump_backoff(model, env.max_power)
    tables = {
        "optimal": optimum.policy,
        "best_constant": constant_power_table(model, power),
        "heuristic": hump_backoff_table(model, urgency, env.max_power),
    }
    sim = {
        name: [
            simulate_average_cost(env, table_policy(t, levels), eval_steps, EVAL_SEED + k)
            for k in range(seeds)
        ]
        for name, t in tables.items()
    }
    return {
        "exact": {
            "optimal": optimum.average_cost,
            "best_constant": const_exact,
            "heuristic": hump_exact,
            "six_rule_direct_search": best_six_rule(rulebase, model, env.max_power),
        },
        "simulated": sim,
        "best_constant_power": power,
        "heuristic_urgency": urgency,
        "optimal_table": optimum.policy.tolist(),
    }


def write_table(out: Path, rates: list[float], res: dict[str, Any]) -> str:
    """A markdown table of every policy's simulated and exact cost and ratio to the optimum."""
    lines = [
        "| λ | optimal | ACFRL | ratio | best 6-rule (exact) | ratio | best constant | ratio "
        "| hump heuristic | ratio | ACFRL exact | ratio |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for j, rate in enumerate(rates):
        opt = res["optimal_cost"][j]
        opt_exact = res["exact"]["optimal_cost"][j]
        six = res["exact"]["six_rule_direct_search_cost"][j]
        acf_exact = res["exact"]["acfrl_cost"][j]
        cells = [f"{rate:g}", f"{opt:.4f}"]
        for key in ("acfrl_cost",):
            cells += [f"{res[key][j]:.4f}", f"{res[key][j] / opt:.4f}"]
        cells += [f"{six:.4f}", f"{six / opt_exact:.4f}"]
        for key in ("best_constant_cost", "heuristic_cost"):
            cells += [f"{res[key][j]:.4f}", f"{res[key][j] / opt:.4f}"]
        cells += [f"{acf_exact:.4f}", f"{acf_exact / opt_exact:.4f}"]
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    (out / "table.md").write_text(text, encoding="utf-8")
    return text


def plot(
    out: Path, rates: list[float], runs: dict[float, list[SeedRun]], res: dict[str, Any]
) -> None:
    """The learning curves and the learned-vs-optimal power surfaces."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(rates)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.0), squeeze=False)
    for j, rate in enumerate(rates):
        ax = axes[0, j]
        steps = np.asarray(runs[rate][0].curve_steps)
        costs = np.array([r.curve_costs for r in runs[rate]])
        ax.plot(steps, costs.mean(axis=0), label="ACFRL (mean of seeds)")
        ax.fill_between(steps, costs.min(axis=0), costs.max(axis=0), alpha=0.3)
        ax.axhline(res["exact"]["optimal_cost"][j], color="k", ls="--", label="optimum (RVI)")
        ax.axhline(res["exact"]["best_constant_cost"][j], color="C3", ls=":", label="best constant")
        ax.axhline(res["exact"]["heuristic_cost"][j], color="C2", ls="-.", label="hump heuristic")
        top = max(res["exact"]["best_constant_cost"][j], costs[:, len(steps) // 10 :].max())
        ax.set_ylim(0.98 * res["exact"]["optimal_cost"][j], 1.05 * top)
        ax.set_title(f"λ = {rate:g}")
        ax.set_xlabel("training steps")
        ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
        if j == 0:
            ax.set_ylabel("exact average cost")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "learning_curves.png", dpi=120)
    plt.close(fig)

    levels = PowerControlEnv().interference_levels
    fig, axes = plt.subplots(2, n, figsize=(3.0 * n, 6.0), squeeze=False, constrained_layout=True)
    for j, rate in enumerate(rates):
        pairs = (
            ("ACFRL (seed 0)", np.asarray(runs[rate][0].table)),
            ("optimal (RVI)", np.asarray(res["optimal_tables"][j])),
        )
        for row, (label, table) in enumerate(pairs):
            ax = axes[row, j]
            im = ax.imshow(
                table,
                origin="lower",
                aspect="auto",
                vmin=0,
                vmax=10,
                cmap="viridis",
                extent=(-0.5, len(levels) - 0.5, -0.5, table.shape[0] - 0.5),
            )
            ax.set_xticks(range(len(levels)), [f"{v:.2g}" for v in levels], fontsize=7)
            ax.set_title(f"{label}, λ = {rate:g}", fontsize=8)
            if row == 1:
                ax.set_xlabel("interference i")
            if j == 0:
                ax.set_ylabel("backlog b")
    fig.colorbar(im, ax=axes, label="power p(b, i)", shrink=0.8)
    fig.savefig(out / "power_surface.png", dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--rates", default="0.1,0.2,0.3,0.4,0.5,0.6")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--steps", type=int, default=1_500_000, help="training steps a run")
    parser.add_argument("--eval-steps", type=int, default=100_000)
    parser.add_argument("--curve-every", type=int, default=10_000)
    parser.add_argument("--rulebase", default=rulebase_path("power_control_actor"))
    parser.add_argument("--tuned-rate", type=float, default=None, help="default: the first rate")
    parser.add_argument("--tuned-rulebase", type=Path, default=None)
    parser.add_argument("--jobs", type=int, default=1, help="parallel training processes")
    args = parser.parse_args(argv)
    rates = [float(r) for r in args.rates.split(",")]
    args.out.mkdir(parents=True, exist_ok=True)
    rulebase = load_rulebase(args.rulebase)
    jobs = [(rate, seed) for rate in rates for seed in range(args.seeds)]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {
            job: pool.submit(
                train_one,
                job[0],
                job[1],
                str(args.rulebase),
                args.steps,
                args.eval_steps,
                args.curve_every,
            )
            for job in jobs
        }
        base = {rate: baselines(rate, args.seeds, args.eval_steps, rulebase) for rate in rates}
        runs: dict[float, list[SeedRun]] = {rate: [] for rate in rates}
        for (rate, _), fut in futures.items():
            run = fut.result()
            runs[rate].append(run)
            with open(args.out / "runs.jsonl", "a", encoding="utf-8") as log:
                record = {k: v for k, v in asdict(run).items() if k != "tuned_yaml"}
                log.write(json.dumps(record) + "\n")
            print(
                f"λ={rate:g} seed={run.seed}: exact {run.exact_cost:.4f} "
                f"(optimum {base[rate]['exact']['optimal']:.4f}), simulated {run.sim_cost:.4f}, "
                f"{run.seconds:.0f} s",
                flush=True,
            )
    res = summarise(rates, runs, base, args)
    (args.out / "results.json").write_text(json.dumps(res, indent=1), encoding="utf-8")
    print(write_table(args.out, rates, res))
    plot(args.out, rates, runs, res)
    tuned_rate = rates[0] if args.tuned_rate is None else args.tuned_rate
    first, rest = runs[tuned_rate][0].tuned_yaml.split("\n", 1)  # the schema line stays first
    tuned = f"{first}\n{tuned_header(tuned_rate, args.steps)}{rest}"
    (args.out / "power_control_actor_tuned.yaml").write_text(tuned, encoding="utf-8")
    if args.tuned_rulebase is not None:
        args.tuned_rulebase.write_text(tuned, encoding="utf-8")
    return res


def tuned_header(rate: float, steps: int) -> str:
    """The provenance comment put above a tuned rulebase."""
    return (
        "# Tuned by examples/acfrl_power_control.py: ACFRL (default ACFRLConfig, seed 0) trained\n"
        f"# {steps} steps on fuzzyrl/PowerControl-v0 with arrival_rate={rate:g} (other env\n"
        "# arguments at their defaults) from the shipped power_control_actor.yaml;\n"
        "# p1..p6 are learned, the labels are the shipped ones.\n"
    )


def summarise(
    rates: list[float], runs: dict[float, list[SeedRun]], base: dict[float, Any], args: Any
) -> dict[str, Any]:
    """The ``results.json`` document."""

    def mean(values: list[float]) -> float:
        return float(np.mean(values))

    return {
        "rates": rates,
        "acfrl_cost": [mean([r.sim_cost for r in runs[x]]) for x in rates],
        "optimal_cost": [mean(base[x]["simulated"]["optimal"]) for x in rates],
        "best_constant_cost": [mean(base[x]["simulated"]["best_constant"]) for x in rates],
        "heuristic_cost": [mean(base[x]["simulated"]["heuristic"]) for x in rates],
        "exact": {
            "acfrl_cost": [mean([r.exact_cost for r in runs[x]]) for x in rates],
            "optimal_cost": [base[x]["exact"]["optimal"] for x in rates],
            "best_constant_cost": [base[x]["exact"]["best_constant"] for x in rates],
            "heuristic_cost": [base[x]["exact"]["heuristic"] for x in rates],
            "six_rule_direct_search_cost": [
                base[x]["exact"]["six_rule_direct_search"] for x in rates
            ],
        },
        "per_seed": {
            f"{x:g}": {
                "acfrl_simulated": [r.sim_cost for r in runs[x]],
                "acfrl_exact": [r.exact_cost for r in runs[x]],
                "consequents": [r.consequents for r in runs[x]],
                "tables": [r.table for r in runs[x]],
                "curve_steps": runs[x][0].curve_steps,
                "curve_costs": [r.curve_costs for r in runs[x]],
                "seconds": [r.seconds for r in runs[x]],
                **{f"{k}_simulated": v for k, v in base[x]["simulated"].items()},
            }
            for x in rates
        },
        "best_constant_power": [base[x]["best_constant_power"] for x in rates],
        "heuristic_urgency": [base[x]["heuristic_urgency"] for x in rates],
        "optimal_tables": [base[x]["optimal_table"] for x in rates],
        "settings": {
            "seeds": args.seeds,
            "train_steps": args.steps,
            "eval_steps": args.eval_steps,
            "eval_seeds": [EVAL_SEED + k for k in range(args.seeds)],
            "rulebase": str(args.rulebase),
            "config": ACFRLConfig().to_dict(),
        },
    }


if __name__ == "__main__":
    main()
