"""Experiment files: what ``fuzzyrl train EXPERIMENT.yaml`` runs, and the run folder it writes.

An experiment file (YAML; every key but ``env`` and ``agent`` optional, ``rulebase`` required by
the agents built from one — :attr:`~fuzzyrl.agents.base.Learner.uses_rulebase`)::

    name: garic-cartpole                   # default: the file's stem
    env: fuzzyrl/CartPoleContinuous-v0     # a Gymnasium id (the fuzzyrl/* ids are registered)
    env_kwargs: {max_episode_steps: 100000}
    agent: garic                           # a name of fuzzyrl.agents.AGENTS
    rulebase: shipped:cartpole_garic.yaml  # shipped with fuzzyrl; else a path from this file
    operators: {conjunction: min}          # override the rulebase's operators (an ablation)
    detune: {low: 0.02, high: 0.1}          # start from a seed-detuned copy (garic.detune)
    config: {learning_rate: 0.05, observation: [x, x_dot, theta, theta_dot]}   # agent's config
    seeds: 3                               # a count (0, 1, 2) or a list of seeds
    n_agents: 3                            # train those seeds as one batched population (below)
    max_trials: 50                         # = total_episodes; or total_steps (or both), or
                                           #   budget: {steps: N, episodes: M}
    stop: {key: truncated, threshold: 1}   # stop a seed when an episode reaches it
    checkpoint_every: {episodes: 10}       # or {steps: N}
    evaluate_every: {episodes: 10, n_episodes: 3, max_steps: 1000}
    out: runs/garic_cartpole               # relative to the working directory

Populations: ``n_agents: N`` trains ``N`` seeds — ``seeds`` if it gives ``N`` of them, else
0 … N−1 — as one batched program (:mod:`fuzzyrl.agents.population`: the agent's population
class, :data:`fuzzyrl.agents.POPULATIONS`; every seed on its own env, ``gym.make`` of the
experiment's), whose members end exactly as the separate seeds would: the run folder is the
same, seed by seed, as without ``n_agents`` (up to ~1e-12 rounding; ``seconds`` in the summary
is then the whole population's time, for every seed). Only agents with a population take
it. In a sweep every trial is one seed, trained alone: ``n_agents`` changes nothing there.
What is batched is the learner; the envs are still stepped one by one, which bounds the gain
(``benchmarks/bench_population.py`` times the learners over vector envs; its results are in
``docs/results.md``).

Multi-agent experiments: an agent whose class is :attr:`~fuzzyrl.agents.base.Learner.multi_agent`
runs on a PettingZoo env named by its module (``env: envs.tileworld_v0``, a module with a
``parallel_env(**env_kwargs)`` factory), built with dicts of the env's spaces keyed by agent name;
an agent and an env of different kinds are a located error. ``evaluate_every: {steps: N,
max_steps: M}`` without ``n_episodes`` tests such a team as the MAC-FRL protocol does: after
every ``N`` training steps, ``M`` greedy steps continuing the same world, one row of
``seed_<s>/eval.csv`` each (the team's and every agent's reward per step of training and of
testing; the summary line shows the last test's team reward per step). With ``n_episodes`` it
evaluates on fresh episodes, as for a single agent.

Matrix games: ``game_file`` names a payoff-table file (:mod:`fuzzyrl.io.payoff_io`, relative to
the experiment file; e.g. ``examples/games/battle_of_the_sexes.yaml``), read and checked with the
experiment, whose players, actions and payoffs are added to ``env_kwargs`` as plain lists (the
arguments ``envs.matrix_game_v0`` takes), so the run folder's summary holds the table and
``fuzzyrl evaluate`` rebuilds the same game. Its problems are located in the payoff file.

Errors are collected and raised together as one :class:`~fuzzyrl.errors.RulebaseError`, each
``file:line:column: message`` with the nearest valid name for a misspelt key, agent or config
field — exactly as for a bad rulebase (the CLI prints them and exits with status 2).

Run folder (``out``)::

    config.yaml          the experiment file as it ran
    summary.json         per seed: episodes, steps, seconds, trials to success, last episode
    learning_curve.png   episode length (or return) per episode: the median over the seeds and
                         their interquartile range, a seed that stopped early (it succeeded,
                         or spent its step budget in fewer episodes) carried at its last value
    seed_<s>/metrics.csv one row an episode (fuzzyrl.train.records.EpisodeRecord; a column
                         return_<agent> for every agent of a multi-agent env)
    seed_<s>/agent.zip   the agent at the end (fuzzyrl.agents.load_learner continues it)
    seed_<s>/tuned*.yaml the learned rulebases (agents built from them: Learner.rulebases)
    seed_<s>/eval.csv    the evaluations (evaluate_every)
    seed_<s>/checkpoints/agent_ep<N>.zip, last.zip

Every file is written atomically (:mod:`fuzzyrl.io.atomic`).
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import json
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ruamel.yaml.comments import CommentedMap

from fuzzyrl.errors import DivergedError, Location, Problem, RulebaseError, did_you_mean
from fuzzyrl.fuzzy.model import RuleBase
from fuzzyrl.io.payoff_io import load_payoff_table
from fuzzyrl.io.yaml_io import DocumentReader, dump_rulebase, read_document, type_name
from fuzzyrl.train.loop import Loop, learn

#: the keys an experiment file may have.
EXPERIMENT_KEYS = (
    "name",
    "description",
    "env",
    "env_kwargs",
    "game_file",
    "agent",
    "rulebase",
    "operators",
    "detune",
    "config",
    "seeds",
    "n_agents",
    "total_steps",
    "total_episodes",
    "max_trials",
    "budget",
    "stop",
    "checkpoint_every",
    "evaluate_every",
    "out",
)
_REQUIRED = ("env", "agent")
#: ``rulebase: shipped:NAME`` names a rulebase shipped with fuzzyrl (``fuzzyrl/rulebases/``);
#: any other value is a path, relative to the experiment file, that must exist.
SHIPPED = "shipped:"
#: upper bounds of an experiment's resource-shaped numbers, checked when it is loaded: seeds (a
#: count or a list's length, also ``n_agents``), and every other count (budgets, periods,
#: evaluation episodes and steps).
MAX_SEEDS = 1000
MAX_BUDGET = 10**9
_PERIOD_KEYS = ("episodes", "steps")
_EVAL_KEYS = ("episodes", "steps", "n_episodes", "max_steps")


@dataclass
class Experiment:
    """A validated experiment file."""

    name: str
    source: str
    text: str
    env: str
    agent: str
    rulebase: Path | None = None
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    operators: dict[str, Any] = field(default_factory=dict)
    detune: dict[str, Any] | None = None
    config: dict[str, Any] = field(default_factory=dict)
    seeds: list[int] = field(default_factory=lambda: [0])
    n_agents: int | None = None
    total_steps: int | None = None
    total_episodes: int | None = None
    stop: tuple[str, float] | None = None
    checkpoint_every: dict[str, int] | None = None
    evaluate_every: dict[str, int] | None = None
    out: Path = Path("runs")

    def make_env(self) -> Any:
        """A fresh env of the experiment (the fuzzyrl ids are registered on first use)."""
        return make_env(self.env, self.env_kwargs)

    def load_rulebase(self) -> RuleBase:
        """The rulebase file, with the experiment's operator overrides."""
        from fuzzyrl import load_rulebase

        if self.rulebase is None:
            raise ValueError(f"{self.source}: no 'rulebase'")
        rb = load_rulebase(self.rulebase)
        if self.operators:
            rb = rb.replace(operators=dataclasses.replace(rb.operators, **self.operators))
        return rb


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


def make_env(name: str, kwargs: Mapping[str, Any]) -> Any:
    """The env ``name`` names: a Gymnasium id (the fuzzyrl/* ids are registered on first use),
    or a module with a PettingZoo ``parallel_env(**kwargs)`` factory (``envs.tileworld_v0``)."""
    if is_parallel_env(name):
        return importlib.import_module(name).parallel_env(**kwargs)
    import gymnasium as gym

    import envs  # noqa: F401 - registers the fuzzyrl/* ids

    return gym.make(name, **kwargs)


def agent_spaces(env: Any) -> tuple[Any, Any]:
    """The observation and action spaces a learner of ``env`` is built with: the env's own, or,
    for a PettingZoo env, dicts of them keyed by agent name."""
    if hasattr(env, "possible_agents"):
        agents = env.possible_agents
        return (
            {a: env.observation_space(a) for a in agents},
            {a: env.action_space(a) for a in agents},
        )
    return env.observation_space, env.action_space


class _Checker:
    """Collects located problems while reading the experiment's mapping."""

    def __init__(self, name: str, text: str, doc: Any):
        self.reader = DocumentReader(name, text, doc)
        self.problems: list[Problem] = []

    def fail(self, path: tuple[str | int, ...], message: str) -> None:
        """A problem at the value ``path`` leads to (a mapping: at its key)."""
        self.problems.append(Problem(self.reader.locate(path), message))

    def fail_key(self, path: tuple[str, ...], message: str) -> None:
        """A problem at the key ``path[-1]`` of the mapping ``path[:-1]`` leads to."""
        node = self.reader.doc
        for key in path[:-1]:
            node = node[key]
        try:
            line, col = node.lc.key(path[-1])
        except KeyError:  # a key set by an override has no place in the file: its parent's
            self.fail(path[:-1], message)
            return
        self.problems.append(Problem(Location(self.reader.name, line + 1, col + 1), message))

    def keys(self, path: tuple[str, ...], node: Any, allowed: tuple[str, ...], what: str) -> bool:
        if not isinstance(node, dict):
            self.fail(path, f"{what} must be a mapping, got {type_name(node)}")
            return False
        for key in node:
            if key not in allowed:
                self.fail_key(
                    (*path, key), f"unknown key '{key}' in {what}" + did_you_mean(key, allowed)
                )
        return True

    def integer(
        self, path: tuple[str, ...], value: Any, minimum: int = 1, maximum: int = MAX_BUDGET
    ) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            self.fail(path, f"'{path[-1]}' must be an integer ≥ {minimum}, got {value!r}")
            return None
        if value > maximum:
            self.fail(path, f"'{path[-1]}' must be at most {maximum}, got {value!r}")
            return None
        return int(value)


def load_experiment(
    path: str | os.PathLike[str], overrides: Mapping[str, Any] | None = None
) -> Experiment:
    """Read and check an experiment file.

    ``overrides`` maps dotted keys (``"config.learning_rate"``) to values set before checking (a
    sweep's points); a problem with an overridden value is located at the key it replaces (or its
    nearest parent).

    Raises
    ------
    RulebaseError
        Every problem found, located (file, line, column).
    OSError
        If the file cannot be read.
    """
    name = os.fspath(path)
    text, doc = read_document(path, kind="experiment", keys=(*_REQUIRED, "..."))
    top = Location(name, 1, 1)
    for dotted, value in (overrides or {}).items():
        _override(doc, dotted.split("."), value)
    chk = _Checker(name, text, doc)
    chk.keys((), doc, EXPERIMENT_KEYS, "the experiment")
    for key in _REQUIRED:
        if key not in doc:
            chk.problems.append(Problem(top, f"missing required key '{key}'"))
        elif not isinstance(doc[key], str):
            chk.fail((key,), f"'{key}' must be a string, got {type_name(doc[key])}")
    exp = Experiment(
        name=str(doc.get("name", Path(name).stem)),
        source=name,
        text=text,
        env=str(doc.get("env", "")),
        agent=str(doc.get("agent", "")),
    )
    _read_agent(chk, doc, exp)
    _read_game_file(chk, doc, exp, Path(name).parent)
    _read_rulebase(chk, doc, exp, Path(name).parent)
    _read_budget(chk, doc, exp)
    _read_population(chk, doc, exp)
    _read_options(chk, doc, exp)
    if chk.problems:
        raise RulebaseError(sorted(chk.problems, key=lambda p: (p.where.line, p.where.column)))
    return exp


def _override(doc: Any, keys: list[str], value: Any) -> None:
    node = doc
    for key in keys[:-1]:
        if not isinstance(node.get(key), dict):
            node[key] = CommentedMap()
        node = node[key]
    node[keys[-1]] = value


def _read_agent(chk: _Checker, doc: Any, exp: Experiment) -> None:
    from fuzzyrl.agents import AGENTS, ConfigError

    if "env" in doc and isinstance(doc["env"], str):
        import gymnasium as gym

        import envs  # noqa: F401 - registers the fuzzyrl/* ids

        if doc["env"] not in gym.registry and not is_parallel_env(doc["env"]):
            chk.fail(
                ("env",), f"unknown env id '{doc['env']}'" + did_you_mean(doc["env"], gym.registry)
            )
        elif isinstance(doc.get("agent"), str) and doc["agent"] in AGENTS:
            multi = AGENTS[doc["agent"]].multi_agent
            if multi != is_parallel_env(doc["env"]):
                chk.fail(
                    ("agent",),
                    f"agent '{doc['agent']}' is "
                    + (
                        "multi-agent: it runs on a PettingZoo env (a module with parallel_env, "
                        "e.g. envs.tileworld_v0), not on a Gymnasium id"
                        if multi
                        else "single-agent: it runs on a Gymnasium id, not on a PettingZoo env"
                    ),
                )
    if "env_kwargs" in doc and chk.keys(
        ("env_kwargs",), doc["env_kwargs"], _own_keys(doc["env_kwargs"]), "env_kwargs"
    ):
        exp.env_kwargs = dict(doc["env_kwargs"])
    if not isinstance(doc.get("agent"), str):
        return
    if exp.agent not in AGENTS:
        chk.fail(("agent",), f"unknown agent '{exp.agent}'" + did_you_mean(exp.agent, AGENTS))
        return
    config = doc.get("config", {})
    if not chk.keys(("config",), config, _own_keys(config), "config"):
        return
    try:
        AGENTS[exp.agent].config_class.from_dict(dict(config))
    except ConfigError as err:
        if err.unknown:
            chk.fail_key(("config", err.field), str(err))
        else:
            chk.fail(("config", err.field), str(err))
    except (TypeError, ValueError) as err:
        chk.fail(("config",), str(err))
    else:
        exp.config = {k: list(v) if isinstance(v, list) else v for k, v in config.items()}


def _own_keys(node: Any) -> tuple[Any, ...]:
    """A mapping's keys (any key is allowed in it); none for a value that is no mapping."""
    return tuple(node) if isinstance(node, dict) else ()


def _read_game_file(chk: _Checker, doc: Any, exp: Experiment, here: Path) -> None:
    """``game_file``: a payoff table whose arrays join ``env_kwargs`` (the module docstring)."""
    if "game_file" not in doc:
        return
    value = doc["game_file"]
    if not isinstance(value, str):
        chk.fail(("game_file",), f"'game_file' must be a path string, got {type_name(value)}")
        return
    path = here / value
    if not path.is_file():
        chk.fail(("game_file",), f"no payoff table '{value}' next to the experiment file")
        return
    try:
        table = load_payoff_table(path)
    except RulebaseError as err:
        chk.problems.extend(err.problems)
        return
    exp.env_kwargs.update(table.env_kwargs())


def _read_rulebase(chk: _Checker, doc: Any, exp: Experiment, here: Path) -> None:
    from fuzzyrl.agents import AGENTS

    value = doc.get("rulebase")
    cls = AGENTS.get(exp.agent)
    if cls is not None and cls.uses_rulebase and value is None:
        chk.problems.append(
            Problem(
                Location(exp.source, 1, 1),
                f"missing required key 'rulebase' (agent '{exp.agent}' is built from one)",
            )
        )
        return
    if value is None:
        return
    if cls is not None and not cls.uses_rulebase:
        chk.fail(("rulebase",), f"agent '{exp.agent}' takes no rulebase")
        return
    if not isinstance(value, str):
        chk.fail(("rulebase",), f"'rulebase' must be a string, got {type_name(value)}")
        return
    from fuzzyrl import rulebase_path

    if value.startswith(SHIPPED):
        try:
            exp.rulebase = Path(rulebase_path(value[len(SHIPPED) :]))
        except FileNotFoundError as err:
            chk.fail(("rulebase",), str(err))
        return
    candidate = here / value
    itself = candidate.is_file() and candidate.resolve() == Path(exp.source).resolve()
    if candidate.is_file() and not itself:
        exp.rulebase = candidate
        return
    message = (
        f"'rulebase: {value}' names this experiment file itself"
        if itself
        else f"no rulebase file '{value}' (relative to the experiment file: {candidate})"
    )
    try:
        rulebase_path(Path(value).name)
        message += f"; for the shipped rulebase of that name write '{SHIPPED}{Path(value).name}'"
    except FileNotFoundError:
        pass
    chk.fail(("rulebase",), message)


def _read_budget(chk: _Checker, doc: Any, exp: Experiment) -> None:
    given = [k for k in ("total_steps", "total_episodes", "max_trials", "budget") if k in doc]
    if not given:
        chk.problems.append(
            Problem(
                Location(exp.source, 1, 1),
                "missing a budget: 'total_steps', 'total_episodes' (or 'max_trials') or "
                "'budget: {steps: N, episodes: M}'",
            )
        )
    episode_keys = [k for k in given if k in ("total_episodes", "max_trials")]
    if len(episode_keys) == 2 or ("budget" in given and len(given) > 1):
        chk.fail((given[-1],), f"give the budget once, not as {' and '.join(given)}")
        return
    values: dict[str, Any] = {k: doc[k] for k in given if k != "budget"}
    where: dict[str, tuple[str, ...]] = {k: (k,) for k in values}
    if "budget" in given and chk.keys(("budget",), doc["budget"], _PERIOD_KEYS, "budget"):
        for k, v in doc["budget"].items():
            key = "total_steps" if k == "steps" else "total_episodes"
            values[key], where[key] = v, ("budget", k)
    for key, value in values.items():
        number = chk.integer(where[key], value)
        if key == "total_steps":
            exp.total_steps = number
        else:
            exp.total_episodes = number
    seeds = doc.get("seeds", 1)
    if isinstance(seeds, list):
        if (
            not 0 < len(seeds) <= MAX_SEEDS
            or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds)
            or len(set(seeds)) != len(seeds)
        ):
            chk.fail(
                ("seeds",),
                f"'seeds' must be a count or a list of integers (1 to {MAX_SEEDS}, distinct, ≥ 0), "
                f"got {seeds!r:.80}",
            )
        else:
            exp.seeds = [int(s) for s in seeds]
    else:
        count = chk.integer(("seeds",), seeds, maximum=MAX_SEEDS)
        if count is not None:
            exp.seeds = list(range(count))


def _read_population(chk: _Checker, doc: Any, exp: Experiment) -> None:
    from fuzzyrl.agents import AGENTS, POPULATIONS

    if "n_agents" not in doc:
        return
    n = chk.integer(("n_agents",), doc["n_agents"], maximum=MAX_SEEDS)
    if n is None:
        return
    if exp.agent in AGENTS and exp.agent not in POPULATIONS:
        chk.fail(
            ("n_agents",),
            f"agent '{exp.agent}' does not train as a population; n_agents works with "
            + ", ".join(sorted(POPULATIONS)),
        )
    elif "detune" in doc and exp.agent in POPULATIONS and POPULATIONS[exp.agent].shared_parameters:
        chk.fail(
            ("n_agents",),
            f"a population of '{exp.agent}' shares one rulebase, and 'detune' gives every seed "
            "its own: train the seeds separately",
        )
    elif "seeds" not in doc:
        exp.seeds, exp.n_agents = list(range(n)), n
    elif len(exp.seeds) != n:
        chk.fail(
            ("n_agents",),
            f"n_agents: {n} but 'seeds' gives {len(exp.seeds)} seeds (give as many, or drop "
            "'seeds' for seeds 0 … n_agents−1)",
        )
    else:
        exp.n_agents = n


def _read_options(chk: _Checker, doc: Any, exp: Experiment) -> None:
    from fuzzyrl.fuzzy.model import Operators

    fields = tuple(f.name for f in dataclasses.fields(Operators))
    if "operators" in doc and chk.keys(("operators",), doc["operators"], fields, "operators"):
        exp.operators = dict(doc["operators"])
    if "detune" in doc and chk.keys(
        ("detune",), doc["detune"], ("low", "high", "jitter", "terms"), "detune"
    ):
        values: dict[str, Any] = {}
        for key, value in doc["detune"].items():
            if key == "terms":
                if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
                    chk.fail(("detune", key), "detune 'terms' must be a list of output terms")
                else:
                    values[key] = list(value)
            elif isinstance(value, bool) or not isinstance(value, int | float):
                chk.fail(
                    ("detune", key), f"detune '{key}' must be a number, got {type_name(value)}"
                )
            else:
                values[key] = float(value)
        exp.detune = values
    if "stop" in doc and chk.keys(("stop",), doc["stop"], ("key", "threshold"), "stop"):
        key = doc["stop"].get("key", "return")
        threshold = doc["stop"].get("threshold")
        if key not in ("return", "length", "truncated"):
            chk.fail(
                ("stop", "key"),
                "stop key must be return, length or truncated"
                + did_you_mean(str(key), ("return", "length", "truncated")),
            )
        elif isinstance(threshold, bool) or not isinstance(threshold, int | float):
            chk.fail(("stop",), f"stop needs a numeric 'threshold', got {threshold!r}")
        else:
            exp.stop = (key, float(threshold))
    for key, allowed in (("checkpoint_every", _PERIOD_KEYS), ("evaluate_every", _EVAL_KEYS)):
        node = doc.get(key)
        if node is None or not chk.keys((key,), node, allowed, key):
            continue
        period = [k for k in _PERIOD_KEYS if k in node]
        if len(period) != 1:
            chk.fail((key,), f"'{key}' needs exactly one of 'episodes' or 'steps'")
            continue
        values = {k: chk.integer((key, k), v) for k, v in node.items()}
        if None not in values.values():
            setattr(exp, key, values)
    if "out" in doc:
        if isinstance(doc["out"], str):
            exp.out = Path(doc["out"])
        else:
            chk.fail(("out",), f"'out' must be a path string, got {type_name(doc['out'])}")
    else:
        exp.out = Path("runs") / exp.name


@dataclass
class SeedResult:
    """What one seed of an experiment produced."""

    seed: int
    folder: Path
    records: list[Any]
    seconds: float
    horizon: int | None
    #: the tests continuing the world (a multi-agent ``evaluate_every`` without ``n_episodes``)
    evaluations: list[dict[str, float]] = field(default_factory=list)

    @property
    def trials_to_success(self) -> int | None:
        from fuzzyrl.agents.garic import trials_to_success

        return None if self.horizon is None else trials_to_success(self.records, self.horizon)

    def metrics(self) -> dict[str, float]:
        """Final numbers of the run (NaN where undefined), as a sweep aggregates them."""
        last = self.records[-1] if self.records else None
        tts = self.trials_to_success
        return {
            "episodes": float(len(self.records)),
            "steps": float(sum(r.length for r in self.records)),
            "seconds": self.seconds,
            "trials_to_success": float("nan") if tts is None else float(tts),
            "last_length": float("nan") if last is None else float(last.length),
            "last_return": float("nan") if last is None else last.ret,
            **{
                f"last_return_{agent}": value
                for agent, value in ({} if last is None else last.agent_returns).items()
            },
            **(
                {
                    "train_reward_per_step": self.evaluations[-1]["train_reward_per_step"],
                    "eval_reward_per_step": self.evaluations[-1]["eval_reward_per_step"],
                }
                if self.evaluations
                else {}
            ),
        }


def episode_horizon(env: Any) -> int | None:
    """The step at which ``env`` truncates an episode: its spec's time limit (what
    ``gym.make(..., max_episode_steps=N)`` sets), else the env's own ``max_episode_steps``."""
    spec = getattr(env, "spec", None)
    if spec is not None and spec.max_episode_steps:
        return int(spec.max_episode_steps)
    value = getattr(env.unwrapped, "max_episode_steps", None)
    return None if value is None else int(value)


def seed_rulebase(exp: Experiment, seed: int, rulebase: RuleBase | None = None) -> RuleBase:
    """The rulebase a seed starts from: the experiment's (``rulebase``, if given, stands for
    it), detuned by the seed when the experiment says so."""
    from fuzzyrl.agents.garic import detune

    rb = exp.load_rulebase() if rulebase is None else rulebase
    return rb if exp.detune is None else detune(rb, seed, **exp.detune)


def make_agent(exp: Experiment, seed: int, env: Any) -> Any:
    """The experiment's agent for one seed (on its detuned rulebase, for an agent built from
    one)."""
    from fuzzyrl.agents import AGENTS

    cls = AGENTS[exp.agent]
    config = cls.config_class.from_dict(exp.config)
    rb = seed_rulebase(exp, seed) if cls.uses_rulebase else None
    return cls.build(*agent_spaces(env), seed, config, rulebase=rb)


def make_population(exp: Experiment, env: Any) -> Any:
    """The experiment's seeds as one population of its agent (each on its own rulebase)."""
    from fuzzyrl.agents import POPULATIONS

    cls = POPULATIONS[exp.agent]
    config = cls.member_class.config_class.from_dict(exp.config)
    base = exp.load_rulebase()
    rulebases = [seed_rulebase(exp, seed, base) for seed in exp.seeds]
    return cls(rulebases, env.observation_space, env.action_space, seeds=exp.seeds, config=config)


def _callbacks(exp: Experiment, folder: Path) -> list[Any]:
    from fuzzyrl.train.callbacks import CheckpointCallback, CSVLogger, StopOnThreshold
    from fuzzyrl.train.evaluation import EvalCallback

    metrics = CSVLogger(folder / "metrics.csv")
    callbacks: list[Any] = [metrics]
    if exp.stop is not None:
        callbacks.append(StopOnThreshold(exp.stop[1], key=exp.stop[0]))
    if exp.checkpoint_every is not None:
        every = exp.checkpoint_every
        callbacks.append(
            CheckpointCallback(
                folder / "checkpoints",
                every_steps=every.get("steps"),
                every_episodes=every.get("episodes"),
                metrics=metrics,
            )
        )
    if exp.evaluate_every is not None and not _tests_continue_the_world(exp):
        every = exp.evaluate_every
        callbacks.append(
            EvalCallback(
                exp.make_env(),
                every_steps=every.get("steps"),
                every_episodes=every.get("episodes"),
                n_episodes=every.get("n_episodes", 3),
                max_steps=every.get("max_steps"),
                log_path=folder / "eval.csv",
            )
        )
    return callbacks


def _tests_continue_the_world(exp: Experiment) -> bool:
    """A multi-agent ``evaluate_every`` without ``n_episodes``: train for ``steps`` steps, then
    test the greedy team for ``max_steps`` steps continuing the same world (the MAC-FRL
    protocol), and so on."""
    from fuzzyrl.agents import AGENTS

    every = exp.evaluate_every
    return every is not None and "n_episodes" not in every and AGENTS[exp.agent].multi_agent


def run_seed(
    exp: Experiment, seed: int, folder: Path, progress_bar: bool = True, resume: bool = False
) -> SeedResult:
    """Train one seed into ``folder`` (metrics.csv, agent.zip, the tuned rulebases,
    checkpoints/, eval.csv).

    ``resume``: a seed whose ``agent.zip`` is there has finished (its result is read back); one
    with ``checkpoints/last.zip`` continues from it (counters, RNG, parameters; the budget
    left), its ``metrics.csv`` keeping the episodes before the checkpoint — the seed's folder
    ends as an uninterrupted run's; any other seed starts afresh.
    """
    from fuzzyrl.agents import load_learner

    folder = Path(folder)
    env = exp.make_env()
    try:
        earlier: list[Any] = []
        if resume and (folder / "agent.zip").is_file():
            agent = load_learner(folder / "agent.zip")
            return _seed_result(agent, env, folder, _read_records(folder, agent), 0.0)
        if resume and (folder / "checkpoints" / "last.zip").is_file():
            agent = load_learner(folder / "checkpoints" / "last.zip")
            earlier = _read_records(folder, agent)
        else:
            agent = make_agent(exp, seed, env)
        start = time.perf_counter()
        description = f"{exp.name} seed {seed}"
        if _tests_continue_the_world(exp):
            records, evaluations = _train_and_test(exp, agent, env, folder, description)
        else:
            records = earlier + learn(
                agent,
                env,
                total_steps=_left(exp.total_steps, agent.num_timesteps),
                total_episodes=_left(exp.total_episodes, agent.num_episodes),
                progress_bar=progress_bar,
                callback=_callbacks(exp, folder),
                description=description,
            )
            evaluations = []
        seconds = time.perf_counter() - start
        return _seed_result(agent, env, folder, records, seconds, evaluations)
    finally:
        env.close()


def _left(budget: int | None, spent: int) -> int | None:
    return None if budget is None else max(budget - spent, 0)


def _read_records(folder: Path, agent: Any) -> list[Any]:
    """The records of a seed's episodes before the agent's current one, from its metrics.csv."""
    import csv

    from fuzzyrl.train.records import EpisodeRecord

    path = folder / "metrics.csv"
    if not path.is_file():
        return []
    named = ("episode", "steps", "return", "length", "terminated", "truncated", "failure")
    records = []
    with open(path, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            if int(row["episode"]) >= agent.num_episodes:
                continue
            extra = {
                k: float(v) for k, v in row.items() if k not in (*named, "budget") and v != ""
            }
            records.append(
                EpisodeRecord(
                    episode=int(row["episode"]),
                    steps=int(row["steps"]),
                    ret=float(row["return"]),
                    length=int(row["length"]),
                    terminated=row["terminated"] == "1",
                    truncated=row["truncated"] == "1",
                    failure=row["failure"] == "1",
                    budget=row.get("budget") == "1",
                    extra=extra,
                )
            )
    if len(records) != agent.num_episodes:
        raise ValueError(
            f"{path}: holds {len(records)} of the {agent.num_episodes} episodes before the "
            "checkpoint: the run folder cannot be resumed (train it again with --overwrite)"
        )
    return records


def _train_and_test(
    exp: Experiment, agent: Any, env: Any, folder: Path, description: str
) -> tuple[list[Any], list[dict[str, float]]]:
    """The MAC-FRL protocol (:func:`_tests_continue_the_world`); the records and one row an
    evaluation: the team's (and every agent's) reward per step of training and of testing."""
    from fuzzyrl.train.callbacks import write_csv

    if exp.total_steps is None:
        raise ValueError(f"{exp.source}: testing in the same world needs 'total_steps'")
    assert exp.evaluate_every is not None
    period = exp.evaluate_every["steps"] if "steps" in exp.evaluate_every else exp.total_steps
    test_steps = exp.evaluate_every.get("max_steps", 1)
    loop = Loop(agent, env)
    callbacks = _callbacks(exp, folder)
    records: list[Any] = []
    rows: list[dict[str, Any]] = []
    trained = 0
    while trained < exp.total_steps:
        steps = min(period, exp.total_steps - trained)
        records += loop.run(total_steps=steps, callback=callbacks, end_episodes=False)
        trained += steps
        row = {"train_steps": trained, **_per_step(loop, steps, "train")}
        loop.run(total_steps=test_steps, learn=False, end_episodes=False)
        rows.append({**row, **_per_step(loop, test_steps, "eval")})
    write_csv(folder / "eval.csv", rows)
    return records, rows


def _per_step(loop: Loop, steps: int, what: str) -> dict[str, float]:
    """The team's and every agent's reward per step over the loop's last run."""
    per_agent = loop.rewards.sum(axis=0) / steps
    out = {f"{what}_reward_per_step": float(per_agent.sum())}
    for agent, value in zip(loop.envs.agents or (), per_agent.tolist(), strict=False):
        out[f"{what}_reward_per_step_{agent}"] = value
    return out


def run_population(exp: Experiment, folder: Path, progress_bar: bool = True) -> list[SeedResult]:
    """Train the experiment's seeds as one population (``n_agents``) into ``folder/seed_<s>``,
    each seed's folder as :func:`run_seed` writes it."""
    envs = [exp.make_env() for _ in exp.seeds]
    folders = [Path(folder) / f"seed_{seed}" for seed in exp.seeds]
    try:
        pop = make_population(exp, envs[0])
        start = time.perf_counter()
        records = learn(
            pop,
            envs,
            total_steps=exp.total_steps,
            total_episodes=exp.total_episodes,
            progress_bar=progress_bar,
            callback=[_callbacks(exp, f) for f in folders],
            description=f"{exp.name} {len(exp.seeds)} seeds",
        )
        seconds = time.perf_counter() - start
        return [
            _seed_result(*member_run, seconds)
            for member_run in zip(pop.members, envs, folders, records, strict=True)
        ]
    finally:
        for env in envs:
            env.close()


def _seed_result(
    agent: Any,
    env: Any,
    folder: Path,
    records: list[Any],
    seconds: float,
    evaluations: list[dict[str, float]] | None = None,
) -> SeedResult:
    """Write the trained agent and its rulebases into ``folder``; the seed's result."""
    from fuzzyrl.io.atomic import atomic_write

    agent.save(folder / "agent.zip")
    for stem, rb in agent.rulebases().items():
        atomic_write(folder / f"{stem}.yaml", dump_rulebase(rb))
    horizon = None if hasattr(env, "possible_agents") else episode_horizon(env)
    return SeedResult(agent.seed, folder, records, seconds, horizon, evaluations or [])


def run_experiment(
    exp: Experiment, seed: int, directory: str | os.PathLike[str], progress_bar: bool = False
) -> dict[str, float]:
    """One seed into ``directory``; its final metrics (the sweep runner's entry point)."""
    return run_seed(exp, seed, Path(directory), progress_bar=progress_bar).metrics()


def run_all(
    exp: Experiment,
    out: str | os.PathLike[str] | None = None,
    progress_bar: bool = True,
    resume: bool = False,
) -> list[SeedResult]:
    """Every seed of ``exp`` into the run folder (see the module docstring); ``resume``
    continues an interrupted run of the same experiment there (:func:`run_seed`)."""
    from fuzzyrl.io.atomic import atomic_write
    from fuzzyrl.train.curves import plot_learning_curve

    folder = Path(out) if out is not None else exp.out
    atomic_write(folder / "config.yaml", exp.text)
    if exp.n_agents is not None:
        results = run_population(exp, folder, progress_bar=progress_bar)
    else:
        results = [
            run_seed(exp, seed, folder / f"seed_{seed}", progress_bar=progress_bar, resume=resume)
            for seed in exp.seeds
        ]
    summary = {
        "name": exp.name,
        "env": exp.env,
        "env_kwargs": exp.env_kwargs,
        "horizon": results[0].horizon if results else None,
        "seeds": {  # NaN (undefined) is written as null: strict JSON
            str(r.seed): {k: None if v != v else v for k, v in r.metrics().items()} for r in results
        },
    }
    atomic_write(folder / "summary.json", json.dumps(summary, indent=1))
    if results and results[0].evaluations:
        plot_learning_curve(
            [[row["eval_reward_per_step"] for row in r.evaluations] for r in results],
            folder / "learning_curve.png",
            ylabel="team reward per step (evaluation)",
            title=exp.name,
            log_y=False,
        )
    else:
        plot_learning_curve(
            [[rec.length for rec in r.records] for r in results],
            folder / "learning_curve.png",
            title=exp.name,
        )
    return results


def summary_line(exp: Experiment, results: list[SeedResult], folder: Path) -> str:
    """One line and the folder: the team reward per evaluation step of a multi-agent run; trials
    to success per seed where success is an episode reaching the env's time limit (the
    experiment stops there, or some seed got there: the cart-pole), else the last episode's
    return per seed."""
    tts = [r.trials_to_success for r in results]
    if results and results[0].evaluations:
        scores = [r.evaluations[-1]["eval_reward_per_step"] for r in results]
        what = (
            f"team reward per evaluation step, mean over {len(scores)} seeds "
            f"{sum(scores) / len(scores):.4g} (per seed: {', '.join(f'{v:.4g}' for v in scores)})"
        )
    elif (
        results
        and results[0].horizon is not None
        and (exp.stop is not None and exp.stop[0] == "truncated" or any(t is not None for t in tts))
    ):
        done = sum(t is not None for t in tts)
        shown = ", ".join("-" if t is None else str(t) for t in tts)
        what = (
            f"trials to success per seed: {shown} ({done}/{len(tts)} seeds had an episode "
            f"last the time limit, {results[0].horizon} steps)"
        )
    else:
        what = "last episode return per seed: " + ", ".join(
            f"{r.records[-1].ret:.4g}" if r.records else "-" for r in results
        )
    return f"{exp.name}: {what}; run folder {folder}"


def train_command(
    path: str,
    out: str | None = None,
    progress_bar: bool = True,
    overwrite: bool = False,
    resume: bool = False,
) -> int:
    """``fuzzyrl train``: load (bad files raise located errors), run, print the summary line.

    A run folder that already holds files is refused (exit 2: an earlier run is never replaced
    or mixed with this one's seeds and checkpoints), unless ``overwrite`` and it is a run folder
    (it has the ``config.yaml`` a run writes first), which is then removed before training.
    """
    import shutil

    exp = load_experiment(path)
    folder = Path(out) if out is not None else exp.out
    if resume and overwrite:
        print("fuzzyrl train: give --resume or --overwrite, not both")
        return 2
    if resume:
        refused = _resumable(exp, folder)
        if refused:
            print(f"{folder}: {refused}")
            return 2
    elif folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        if not overwrite:
            print(
                f"{folder}: already holds a run (or other files); give another --out, or "
                "--overwrite to replace an earlier run"
            )
            return 2
        if not (folder / "config.yaml").is_file():
            print(f"{folder}: not a run folder (no config.yaml); --overwrite leaves it alone")
            return 2
        shutil.rmtree(folder)
    try:
        results = run_all(exp, folder, progress_bar=progress_bar, resume=resume)
    except DivergedError as err:  # no summary is written: the run is never counted a success
        print(f"{exp.source}: {err}; the run is stopped (no summary.json)")
        return 2
    except ValueError as err:  # the agent refuses the rulebase / spaces (e.g. an input missing)
        print(f"{exp.source}: {err}")
        return 2
    print(summary_line(exp, results, folder))
    return 0


def _resumable(exp: Experiment, folder: Path) -> str | None:
    """Why ``folder`` cannot be resumed as a run of ``exp`` (None: it can)."""
    if not (folder / "config.yaml").is_file():
        return "not a run folder (no config.yaml) to resume"
    if (folder / "config.yaml").read_text(encoding="utf-8") != exp.text:
        return (
            "holds a run of another experiment (its config.yaml differs from "
            f"{exp.source}): --resume continues the same experiment only"
        )
    if exp.n_agents is not None or _tests_continue_the_world(exp) or exp.evaluate_every:
        return (
            "--resume continues single seeds without evaluate_every (not a population, nor "
            "evaluations): train it again with --overwrite"
        )
    return None


def evaluate_command(
    run_dir: str, episodes: int = 3, max_steps: int | None = None, deterministic: bool = True
) -> int:
    """``fuzzyrl evaluate``: every seed's final agent on the run's env, without learning."""
    from fuzzyrl.agents import load_learner
    from fuzzyrl.agents.base import space_to_dict
    from fuzzyrl.errors import SavedAgentError
    from fuzzyrl.train.evaluation import evaluate_policy

    folder = Path(run_dir)
    summary_path = folder / "summary.json"
    if not summary_path.is_file():
        print(f"{run_dir}: not a run folder (no summary.json; 'fuzzyrl train' writes one)")
        return 2
    try:
        summary = _read_summary(summary_path)
        env = make_env(summary["env"], summary["env_kwargs"])
    except (SavedAgentError, TypeError, ValueError, LookupError, ImportError) as err:
        print(f"{summary_path}: {err}")
        return 2
    try:
        for seed in summary["seeds"]:
            path = folder / f"seed_{seed}" / "agent.zip"
            agent = load_learner(path)
            saved_spaces = [space_to_dict(s) for s in (agent.observation_space, agent.action_space)]
            if saved_spaces != [space_to_dict(s) for s in agent_spaces(env)]:
                print(
                    f"{path}: the agent was trained on other spaces than {summary['env']}'s "
                    "(observation or action space differs): not evaluated"
                )
                return 2
            returns, lengths = evaluate_policy(
                agent, env, n_episodes=episodes, max_steps=max_steps, deterministic=deterministic
            )
            print(
                f"seed {seed}: mean return {sum(returns) / len(returns):.6g}, mean length "
                f"{sum(lengths) / len(lengths):.6g} steps over {episodes} episodes "
                f"({'deterministic' if deterministic else 'stochastic'})"
            )
    except SavedAgentError as err:
        print(err)
        return 2
    finally:
        env.close()
    return 0


def _read_summary(path: Path) -> dict[str, Any]:
    """A run folder's ``summary.json``, checked for what ``evaluate`` reads from it."""
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as err:
        raise ValueError(f"not valid JSON ({err})") from None
    if not isinstance(summary, dict):
        raise ValueError("not a JSON object")
    summary.setdefault("env_kwargs", {})
    if not isinstance(summary.get("env"), str) or not isinstance(summary["env_kwargs"], dict):
        raise ValueError("'env' must be an env id and 'env_kwargs' a mapping")
    seeds = summary.get("seeds")
    if not isinstance(seeds, dict) or not all(s.lstrip("-").isdigit() for s in seeds):
        raise ValueError("'seeds' must map seed numbers to their results")
    return summary
