"""The PettingZoo parallel loop: drives a ``ParallelEnv`` with a multi-agent learner (a team).

:func:`fuzzyrl.train.loop.run` drives one Gymnasium agent; a multi-agent env asks every live agent
for an action at once and answers with per-agent dicts. A team is a
:class:`~fuzzyrl.agents.base.Learner` with ``multi_agent = True``; one step here::

    actions = team.act(observations)              # or team.predict(observations) when testing
    next_observations, rewards, terminations, truncations, infos = env.step(actions)
    team.observe(observations, actions, rewards, next_observations, terminations, truncations,
                 infos)

A :class:`Runner` keeps one env and one team across calls, so that a protocol can train for some
steps and then test, without learning, on the steps that follow in the *same* episode (the MAC-FRL
tileworld protocol: 1 000 training steps, then 100 test steps). When an episode ends (every agent
terminated or truncated) the next call resets the env with
:func:`~fuzzyrl.train.records.episode_seed` ``(seed, k, stream)``, so a run depends only on its seed
(``stream`` 0 for training, 1 for evaluation, as in the single-agent loop).

Multi-agent experiment files
----------------------------
``fuzzyrl train EXPERIMENT.yaml`` runs a *team* (an ``agent:`` of :data:`fuzzyrl.agents.AGENTS`
whose class has ``multi_agent = True``) on a PettingZoo env named by its module (``env:
envs.tileworld_v0``, a module with a ``parallel_env(**env_kwargs)`` factory), with the keys of
:mod:`fuzzyrl.train.experiment` (``rulebase``, ``config``, ``seeds``, ``total_steps``, ``out``)::

    env: envs.tileworld_v0
    env_kwargs: {radius: 5.0}
    agent: mac_frl
    rulebase: tileworld_perception.yaml
    config: {kind: coordinating}
    seeds: 20
    total_steps: 1000                       # training steps
    evaluate_every: {steps: 1000, max_steps: 100}

``evaluate_every`` tests the greedy team (no learning) every ``steps`` training steps: with
``max_steps`` only, for that many steps *continuing the current world* (the MAC-FRL protocol);
with ``n_episodes``, on that many fresh evaluation episodes (``stream`` 1; ``max_steps`` caps
their length). Run folder: ``config.yaml``; ``summary.json`` (per seed: steps, seconds, the team
reward per step of training and of the last evaluation); ``learning_curve.png`` (team reward
per evaluation); ``seed_<s>/eval.csv`` (one row an evaluation) and ``seed_<s>/tuned*.yaml`` (the
learned rulebases, :meth:`~fuzzyrl.agents.base.Learner.rulebases`).
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fuzzyrl.train.records import episode_seed

if TYPE_CHECKING:  # pragma: no cover
    from fuzzyrl.agents.base import Learner
    from fuzzyrl.train.experiment import Experiment

Observations = dict[str, Any]

__all__ = ["Runner", "is_parallel_env", "run_parallel_experiment", "train_command"]


class Runner:
    """Steps a PettingZoo ``ParallelEnv`` with a team, across calls and episodes.

    Parameters
    ----------
    team
        The multi-agent learner.
    env
        The ``ParallelEnv``; its ``possible_agents`` order is the column order of the rewards.
    seed
        Seeds the env's resets (:func:`~fuzzyrl.train.records.episode_seed`).
    stream
        0 for a training run, 1 for an evaluation run (independent resets).
    """

    def __init__(self, team: Learner, env: Any, seed: int, stream: int = 0) -> None:
        self.team = team
        self.env = env
        self.seed = int(seed)
        self.stream = int(stream)
        self.episodes = 0
        self.steps = 0
        self._observations: Observations | None = None

    def _reset(self) -> Observations:
        observations, infos = self.env.reset(
            seed=episode_seed(self.seed, self.episodes, stream=self.stream)
        )
        self.episodes += 1
        self.team.on_episode_start(observations, infos)
        return observations

    def run(self, steps: int, learn: bool) -> np.ndarray:
        """Play ``steps`` joint steps; return the rewards, ``[steps, n_agents]`` (0 once dead).

        ``learn=True`` acts with the team's ``act`` and calls its ``observe`` (and
        ``on_episode_end`` where the episode ends); ``learn=False`` acts with its ``predict`` and
        learns nothing. The episode in progress continues from
        the previous call; a new one starts (reset) whenever the env has no live agent left.
        """
        agents = list(self.env.possible_agents)
        rewards = np.zeros((int(steps), len(agents)))
        observations = self._observations
        for t in range(int(steps)):
            if observations is None or not self.env.agents:
                observations = self._reset()
            actions = self.team.act(observations) if learn else self.team.predict(observations)
            next_obs, reward, terminations, truncations, infos = self.env.step(actions)
            if learn:
                self.team.observe(
                    observations, actions, reward, next_obs, terminations, truncations, infos
                )
                self.team.num_timesteps += 1
                if not self.env.agents:
                    self.team.on_episode_end(terminations, truncations, infos)
                    self.team.num_episodes += 1
            rewards[t] = [reward.get(agent, 0.0) for agent in agents]
            observations = next_obs
            self.steps += 1
        self._observations = observations
        return rewards


# -- multi-agent experiment files ------------------------------------------------------------------
def is_parallel_env(name: str) -> bool:
    """Whether ``name`` is an importable module with a PettingZoo ``parallel_env`` factory."""
    if not name or "/" in name:
        return False
    try:
        if importlib.util.find_spec(name) is None:
            return False
    except (ImportError, ValueError):
        return False
    return hasattr(importlib.import_module(name), "parallel_env")


def _evaluate(runner: Runner, every: dict[str, int], seed: int) -> float:
    """Team reward per step of the greedy team, as ``evaluate_every`` describes."""
    if "n_episodes" in every:
        fresh = Runner(runner.team, runner.env, seed, stream=1)
        steps = every["n_episodes"] * runner.env.max_cycles
    else:
        fresh, steps = runner, every.get("max_steps", 1)
    return float(fresh.run(steps, learn=False).sum(axis=1).mean())


def run_parallel_experiment(
    exp: Experiment, out: str | Path | None = None, progress_bar: bool = True
) -> dict[str, dict[str, float]]:
    """Every seed of a multi-agent experiment into its run folder; per seed, its final numbers.

    Raises
    ------
    ValueError
        If the agent is not a team or the env not a PettingZoo module (or the reverse).
    """
    from fuzzyrl.agents import AGENTS
    from fuzzyrl.io.atomic import atomic_write
    from fuzzyrl.io.yaml_io import dump_rulebase
    from fuzzyrl.train.callbacks import write_csv
    from fuzzyrl.train.curves import plot_learning_curve

    cls = AGENTS[exp.agent]
    if not cls.multi_agent or not is_parallel_env(exp.env):
        raise ValueError(
            f"agent '{exp.agent}' and env '{exp.env}': a team (mac_frl, coevolutionary_prl) "
            "runs on a PettingZoo module (envs.tileworld_v0), a single agent on a Gymnasium id"
        )
    if exp.total_steps is None:
        raise ValueError(f"{exp.source}: a multi-agent experiment needs 'total_steps'")
    folder = Path(out) if out is not None else exp.out
    atomic_write(folder / "config.yaml", exp.text)
    module = importlib.import_module(exp.env)
    period = (exp.evaluate_every or {}).get("steps", exp.total_steps)
    summary: dict[str, dict[str, float]] = {}
    curves = []
    for seed in exp.seeds:
        env = module.parallel_env(**exp.env_kwargs)
        config = cls.config_class.from_dict(exp.config)
        agents = env.possible_agents
        team = cls.build(
            {a: env.observation_space(a) for a in agents},
            {a: env.action_space(a) for a in agents},
            seed,
            config,
            exp.load_rulebase(),
        )
        runner = Runner(team, env, seed)
        start = time.perf_counter()
        rows, trained = [], 0
        while trained < exp.total_steps:
            steps = min(period, exp.total_steps - trained)
            train = float(runner.run(steps, learn=True).sum(axis=1).mean())
            trained += steps
            score = _evaluate(runner, exp.evaluate_every, seed) if exp.evaluate_every else np.nan
            rows.append(
                {
                    "train_steps": trained,
                    "train_reward_per_step": train,
                    "eval_reward_per_step": float(score),
                }
            )
            if progress_bar:
                print(f"{exp.name} seed {seed}: {trained} steps, evaluation {score:.4g}")
        seed_dir = folder / f"seed_{seed}"
        write_csv(seed_dir / "eval.csv", rows)
        for stem, rb in team.rulebases().items():
            atomic_write(seed_dir / f"{stem}.yaml", dump_rulebase(rb))
        curves.append([r["eval_reward_per_step"] for r in rows])
        summary[str(seed)] = {
            "steps": float(exp.total_steps),
            "seconds": time.perf_counter() - start,
            "train_reward_per_step": float(np.mean([r["train_reward_per_step"] for r in rows])),
            "eval_reward_per_step": rows[-1]["eval_reward_per_step"],
        }
    atomic_write(
        folder / "summary.json",
        json.dumps({"name": exp.name, "env": exp.env, "seeds": summary}, indent=1),
    )
    plot_learning_curve(
        curves,
        folder / "learning_curve.png",
        ylabel="team reward per step (evaluation)",
        title=exp.name,
        log_y=False,
    )
    return summary


def train_command(exp: Experiment, out: str | Path | None, progress_bar: bool = True) -> int:
    """``fuzzyrl train`` of a multi-agent experiment: run it, print one summary line."""
    folder = Path(out) if out is not None else exp.out
    summary = run_parallel_experiment(exp, folder, progress_bar=progress_bar)
    scores = [s["eval_reward_per_step"] for s in summary.values()]
    print(
        f"{exp.name}: team reward per evaluation step, mean over {len(scores)} seeds "
        f"{np.mean(scores):.4g} (per seed: {', '.join(f'{v:.4g}' for v in scores)}); "
        f"run folder {folder}"
    )
    return 0
