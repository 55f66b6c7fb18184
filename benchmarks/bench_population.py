"""Populations: 64 agents trained as one batched program vs 64 sequential runs, same steps.

    python benchmarks/bench_population.py --out DIR [--agents 64] [--steps 300] [--rounds 3]

For FQL (``fql_cartpole`` on Gymnasium's ``CartPole-v1``; ε-greedy, and Boltzmann as
``fql-boltzmann``) and GARIC (the detuned 13-rule base on ``fuzzyrl/CartPoleContinuous-v0``,
default config): ``--agents`` single agents (seeds 0, 1, ...) trained one
after the other by :func:`fuzzyrl.train.loop.learn`, each on its own env for ``--steps`` steps,
against the population of the same seeds (:mod:`fuzzyrl.agents.population`) for the same steps,

* **list**: over one single env a member (``gym.make``), stepped in turn;
* **vector**: over the env's native vector env without autoreset, whose ``reset(seed=[...],
  options={"reset_mask": mask})`` resets sub-env ``i`` as the single env resets with that seed:
  ``CartPoleContinuousVectorEnv(autoreset_mode="disabled")`` for GARIC; Gymnasium's
  ``CartPoleVectorEnv`` lacks that mode, so for FQL it is added here by :func:`seeded_resets`
  (a stand-in written in this benchmark, not part of the library).

Both populations are checked against the sequential runs (records, learned arrays and RNG
states; 1e-9): ``identical`` in the results. PRL's learner is a component without an env
(:func:`bench_prl`: a synthetic stream of candidates; its "vector" is one ``PerceptionQ`` of
``--agents`` rows). Times
are CPU (process) time — the machine is shared; wall-clock is reported too. Each mode is timed
``--rounds`` times, the modes in turn within a round (a change of the machine's load then falls
on all of them); the least time of each is reported, with the median and every round's (the
speedup of the medians as ``speedup_median``); the population is checked on the first round.
``DIR/results.json``::

    {"speedup": {"fql": ..., "fql-boltzmann": ..., "garic": ..., "prl": ...},  # vector population
                                                        #   vs sequential runs (least CPU times)
     "agent_steps_per_s": {"fql": ..., ...},            # of the vector population
     "learners": {"fql": {...every mode's times, speedups and rates...}, "garic": {...}}}

Not a test: timings belong here.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode

import envs  # noqa: F401 - registers the fuzzyrl/* ids
from envs.cartpole_continuous import CartPoleContinuousVectorEnv
from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.agents.fql import FQL, FQLConfig, FQLPopulation
from fuzzyrl.agents.garic import GARIC, GARICConfig, detune
from fuzzyrl.agents.garic_population import GARICPopulation
from fuzzyrl.agents.prl import PerceptionQ, PRLConfig
from fuzzyrl.train.loop import learn

TOL = 1e-9


def seeded_resets(base: type) -> type:
    """``base`` (a native cart-pole vector env) without autoreset, reset sub-env by sub-env.

    ``reset(seed=[...], options={"reset_mask": mask})`` draws sub-env ``i``'s start state as the
    single cart-pole's ``reset(seed=seed[i])`` does (uniform on ±0.05 from
    ``gymnasium.utils.seeding.np_random(seed[i])``). Writes the env's ``state``, ``steps`` and
    ``prev_done`` arrays: a stand-in for the feature in the env itself.
    """

    class SeededResets(base):  # type: ignore[misc, valid-type]
        metadata = {**base.metadata, "autoreset_mode": AutoresetMode.DISABLED}

        def reset(
            self, *, seed: Any = None, options: dict[str, Any] | None = None
        ) -> tuple[np.ndarray, dict[str, Any]]:
            if self.state is None:
                super().reset(seed=0)
            mask = (options or {}).get("reset_mask", np.ones(self.num_envs, dtype=bool))
            seeds = seed if isinstance(seed, list) else [seed] * self.num_envs
            for i in np.flatnonzero(mask):
                rng, _ = seeding.np_random(seeds[i])
                self.state[:, i] = rng.uniform(-0.05, 0.05, size=(4,))
            self.steps[mask] = 0
            self.prev_done[mask] = False
            return self.state.T.astype(np.float32), {}

    return SeededResets


def _garic_rulebase() -> Any:
    return detune(load_rulebase(rulebase_path("cartpole_garic")), 0)


#: learner → (agent class, population class, env id, vector env without autoreset (a callable
#: of num_envs), rulebase, config)
LEARNERS: dict[str, tuple[type, type, str, Callable[..., Any], Callable[[], Any], Any]] = {
    "fql": (
        FQL,
        FQLPopulation,
        "CartPole-v1",
        seeded_resets(CartPoleVectorEnv),
        lambda: load_rulebase(rulebase_path("fql_cartpole")),
        FQLConfig(discount=0.99, learning_rate=0.05, trace_decay=0.9, epsilon=0.1, q_init=100.0),
    ),
    "fql-boltzmann": (
        FQL,
        FQLPopulation,
        "CartPole-v1",
        seeded_resets(CartPoleVectorEnv),
        lambda: load_rulebase(rulebase_path("fql_cartpole")),
        FQLConfig(
            discount=0.99,
            learning_rate=0.05,
            trace_decay=0.9,
            exploration="boltzmann",
            temperature=1.0,
            q_init=100.0,
        ),
    ),
    "garic": (
        GARIC,
        GARICPopulation,
        "fuzzyrl/CartPoleContinuous-v0",
        lambda num_envs: CartPoleContinuousVectorEnv(num_envs, autoreset_mode="disabled"),
        _garic_rulebase,
        GARICConfig(observation=("x", "x_dot", "theta", "theta_dot")),
    ),
}


def _timed(fn: Callable[[], Any]) -> tuple[Any, float, float]:
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.process_time() - c, time.perf_counter() - w


def _measure(
    prepare: dict[str, Callable[[], Callable[[], Any]]], rounds: int, agent_steps: int
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Time every mode ``rounds`` times, the modes in turn within a round (so that a change of
    the machine's load falls on all of them alike); ``prepare[mode]()`` builds the agents and
    envs (not timed) and returns the run to time. Returns each mode's times — the least over
    the rounds (the run least disturbed by the other processes of a shared machine: what
    ``timeit`` advises), the median and every round's — and each mode's first outcome."""
    cpu: dict[str, list[float]] = {m: [] for m in prepare}
    wall: dict[str, list[float]] = {m: [] for m in prepare}
    outcomes: dict[str, Any] = {}
    for _ in range(rounds):
        for mode, make in prepare.items():
            out, c, w = _timed(make())
            cpu[mode].append(c)
            wall[mode].append(w)
            outcomes.setdefault(mode, out)
    times = {
        m: {
            "cpu_s": min(cpu[m]),
            "wall_s": min(wall[m]),
            "cpu_s_median": statistics.median(cpu[m]),
            "cpu_s_rounds": cpu[m],
            "agent_steps_per_s": agent_steps / min(cpu[m]),
        }
        for m in prepare
    }
    seq = times["sequential"]
    for m in prepare:
        if m != "sequential":
            times[m]["speedup"] = seq["cpu_s"] / times[m]["cpu_s"]
            times[m]["speedup_median"] = seq["cpu_s_median"] / times[m]["cpu_s_median"]
            times[m]["speedup_wall"] = seq["wall_s"] / times[m]["wall_s"]
    return times, outcomes


def _learned(agent: Any) -> list[np.ndarray]:
    names = ("q", "e") if isinstance(agent, FQL) else ("aen_a", "aen_b", "aen_c")
    return [agent.fis.params, *(getattr(agent, n) for n in names)]


def _same(singles: list[tuple[Any, list]], pop: Any, records: list[list]) -> bool:
    for (agent, recs), member, mrecs in zip(singles, pop.members, records, strict=True):
        if (
            len(recs) != len(mrecs)
            or member.rng.bit_generator.state != agent.rng.bit_generator.state
        ):
            return False
        for a, b in zip(recs, mrecs, strict=True):
            ra, rb = a.row(), b.row()
            if ra.keys() != rb.keys() or not np.allclose(
                list(ra.values()), list(rb.values()), rtol=TOL, atol=TOL
            ):
                return False
        for x, y in zip(_learned(agent), _learned(member), strict=True):
            if not np.allclose(x, y, rtol=TOL, atol=TOL):
                return False
    return True


def bench(name: str, n_agents: int, steps: int, rounds: int) -> dict[str, Any]:
    agent_cls, pop_cls, env_id, vector_cls, make_rulebase, config = LEARNERS[name]
    rb = make_rulebase()
    env = gym.make(env_id)
    spaces = (env.observation_space, env.action_space)
    seeds = list(range(n_agents))

    def sequential() -> Callable[[], Any]:
        pairs = [(agent_cls(rb, *spaces, seed=s, config=config), gym.make(env_id)) for s in seeds]
        return lambda: [(a, learn(a, e, total_steps=steps, progress_bar=False)) for a, e in pairs]

    def population(make_envs: Callable[[], Any]) -> Callable[[], Callable[[], Any]]:
        def prepare() -> Callable[[], Any]:
            pop, batch = pop_cls(rb, *spaces, seeds=seeds, config=config), make_envs()
            return lambda: (pop, learn(pop, batch, total_steps=steps, progress_bar=False))

        return prepare

    times, outcomes = _measure(
        {
            "sequential": sequential,
            "list": population(lambda: [gym.make(env_id) for _ in seeds]),
            "vector": population(lambda: vector_cls(num_envs=n_agents)),
        },
        rounds,
        n_agents * steps,
    )
    for mode in ("list", "vector"):
        times[mode]["identical"] = _same(outcomes["sequential"], *outcomes[mode])
    return {"env": env_id, "agents": n_agents, "steps": steps, "rounds": rounds, **times}


def bench_prl(n_agents: int, steps: int, rounds: int, candidates: int = 8) -> dict[str, Any]:
    """PRL's learner on a stream of ``candidates`` random percepts a step (no env: a component).

    Each of ``n_agents`` learners (tileworld perception rulebase, seeds 0, 1, ...) scores its
    candidates, picks one (ε-greedy), is rewarded by the pick's first percept and takes its
    TD(λ) step; sequentially, as single :class:`PerceptionQ` learners (one row each), then as
    one :class:`PerceptionQ` of ``n_agents`` rows (a generator a row).
    """
    rb = load_rulebase(rulebase_path("tileworld_perception"))
    config = PRLConfig(epsilon=0.1, trace_decay=0.5)
    world = np.random.default_rng(0).uniform(0.0, 1.0, (steps + 1, n_agents, candidates, 2))
    never = np.zeros(n_agents, dtype=bool)

    def train(q: PerceptionQ, rows: slice) -> PerceptionQ:
        index = np.arange(n_agents)[rows]
        for t in range(steps):
            k, F = q.choose(world[t, rows])
            reward = world[t, index, k, 0] - 0.5
            q.update(F[np.arange(len(k)), k], reward, q.features(world[t + 1, rows]), never[rows])
        return q

    def sequential() -> Callable[[], Any]:
        learners = [PerceptionQ(rb, config, np.random.default_rng(s)) for s in range(n_agents)]
        return lambda: [train(q, slice(i, i + 1)) for i, q in enumerate(learners)]

    def population() -> Callable[[], Any]:
        pop = PerceptionQ(rb, config, [np.random.default_rng(s) for s in range(n_agents)])
        return lambda: train(pop, slice(None))

    times, outcomes = _measure(
        {"sequential": sequential, "vector": population}, rounds, n_agents * steps
    )
    pop = outcomes["vector"]
    times["vector"]["identical"] = all(
        np.allclose(theta, q.theta[0], rtol=TOL, atol=TOL)
        and rng.bit_generator.state == q.draws.bit_generator.state
        for theta, rng, q in zip(pop.theta, pop.draws.rngs, outcomes["sequential"], strict=True)
    )
    env = f"synthetic: {candidates} candidates a step"
    return {"env": env, "agents": n_agents, "steps": steps, "rounds": rounds, **times}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--agents", type=int, default=64)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=3, help="timings a mode (the least)")
    names = [*LEARNERS, "prl"]
    parser.add_argument("--learners", nargs="+", default=names, choices=names)
    args = parser.parse_args(argv)
    learners = {}
    for name in args.learners:
        if name == "prl":
            r = bench_prl(args.agents, args.steps, args.rounds)
        else:
            r = bench(name, args.agents, args.steps, args.rounds)
        learners[name] = r
        print(
            f"{name}: sequential {r['sequential']['agent_steps_per_s']:.0f} agent-steps/s; "
            + "; ".join(
                f"{m} population {r[m]['agent_steps_per_s']:.0f} agent-steps/s, "
                f"{r[m]['speedup']:.1f}x (median {r[m]['speedup_median']:.1f}x, "
                f"wall {r[m]['speedup_wall']:.1f}x), "
                f"identical {r[m]['identical']}"
                for m in ("list", "vector")
                if m in r
            ),
            flush=True,
        )
    results = {
        "speedup": {k: v["vector"]["speedup"] for k, v in learners.items()},
        "agent_steps_per_s": {k: v["vector"]["agent_steps_per_s"] for k, v in learners.items()},
        "learners": learners,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(results, indent=1))
    return results


if __name__ == "__main__":
    main()
