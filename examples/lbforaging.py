"""The level-based-foraging report's experiments: tabular, joint-action and deep Q-learners.

Seed ``002`` (a third-year project report, April 2024): (a) one agent, one item — tabular Q and
SARSA learn to walk the shortest path ("by the end only requiring on average 5 steps");
(b) two agents who must both stand on the item — one Q over the 16 joint actions (team Q here)
beside independent learners; LBF 8×8, 2 players, 2 foods — independent DQNs with replay and
target networks reach "a reward of 0.8, with the maximum being 1" (its figure 10), fail with a
learning rate of 0.005 (figure 11), and under forced cooperation fail without its reward shaping
and succeed with it (figures 12–13). Stable-Baselines3's DQN and PPO, one model for both agents
through SuperSuit (:mod:`envs.sb3_vec`), are the off-the-shelf baselines on the same env.

Parts (``--parts``, all by default; a run adds its parts to an existing ``DIR/results.json``;
``--learners`` keeps some rows of the LBF table, e.g. ``dqn,dqn_lr_0.005``):

* ``task_a`` — Q-learning and SARSA on ``fuzzyrl/GridItem-v0`` (8 × 8), ``--episodes-a``
  episodes, γ 0.99, α 0.1, ε from 1 × 0.995 an episode down to 0.01 (ours: the report decays ε
  "exponentially each episode"). ``steps_to_item`` is the mean length of a seed's last 100
  training episodes; beside it the mean shortest path of those episodes' starts is not known to
  the loop, so the greedy policy is also run on 200 fixed starts (``greedy_excess_steps``: steps
  beyond the shortest path, 0 when optimal).
* ``task_b`` — team Q (one table over the 16 joint actions) and independent Q-learners on
  ``envs.joint_item_v0`` (state ``--state-b``), ``--episodes-b`` episodes, the same settings with
  ε × 0.999 an episode; the fraction of the last 500 episodes that collect the item and their
  mean length.
* ``lbf`` — LBF 8×8, 2 players (levels 1 and 2, the report's), 2 foods (levels 1–3), 50 steps
  an episode, trained for ``--steps`` env steps with the report's rewards for that setting (the
  package's ×100, −1 an action): independent DQNs (``dqn``, one network, target and memory an
  agent: the report's Algorithm 2, with its authors' settings where the report gives none —
  :data:`DQN_LBF`; ε falls over the authors' 360 000 steps or, on a shorter budget, over its
  first half [ours]), SB3's DQN (the same settings in SB3's units) and PPO (SB3's defaults).
  Every ``--eval-every`` steps the greedy policy plays 20 evaluation episodes and their mean
  return *in the package's reward* (at most 1 an episode, summed over the agents) is the curve
  [ours: the report plots the training episodes' moving average]; ``final_return`` is the last
  evaluation's. ``reference_return`` is a uniformly random policy's on 200 episodes (the first
  20 the evaluation's), in the mixed and the forced-cooperation setting.
* ``fuzzy`` — the same runs for fuzzyrl's fuzzy agents over the shipped perception rulebase
  ``lbf_perception.yaml`` (:mod:`fuzzyrl.agents.lbf_fql`): FQL with parameter sharing (one q
  table, both agents' steps; every candidate starting equal) and the hand-written perception
  agent (the rulebase as written, no learning: its curve is flat).
* ``shaping`` — forced cooperation (every food at the agents' summed level), independent DQNs
  with the report's shaping (``shaping: true`` of :mod:`envs.lbforaging_v0`) and without it
  (the package's reward ×100, −1 an action), evaluated as above.
* ``variants`` — the report's failing DQNs: learning rate 0.005 (its figure 11) and the naive
  DQN (figure 9: no replay, no target network, every transition learned as it comes).

The LBF parts run seed by seed (every learner's seed 0, then seed 1, …) and everything is saved
after each seed, so a job cut short keeps every learner's first seeds.

Writes ``DIR/results.json`` (``steps_to_item`` {q, sarsa: [a seed]}, ``final_return`` {dqn,
sb3_dqn, sb3_ppo, fql, perception: [a seed]}, ``shaping`` {with, without: [a seed]},
``dqn_variants`` {lr_0.005, naive: [a seed]}, ``joint_item`` {team_q, independent_q: {...}},
``reference_return`` {random, random_forced_coop}, ``training_return`` {a table row: [a seed]}
— the mean return in the package's reward of a run's last 100 training episodes, the report's
measure —, ``cpu_seconds`` {a table row: [a seed]}, the budgets), ``DIR/results.md`` (the
table, a learner a row: final greedy return over seeds, the env steps at which the median curve
first reaches the report's 0.8 and 90 % of its own final value, the training return) and the
curves (median and interquartile band over seeds) as PNGs::

    python examples/lbforaging.py --seeds 10 --out runs/lbforaging
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

# run as a script, this file's folder comes first on sys.path, and `import lbforaging` (in
# envs.lbforaging_v0) would import this file instead of the package
if sys.path and Path(sys.path[0]).resolve() == Path(__file__).resolve().parent:
    sys.path.pop(0)

import gymnasium as gym  # noqa: E402
import numpy as np

import envs  # noqa: F401 - registers fuzzyrl/GridItem-v0
from envs import joint_item_v0, lbforaging_v0
from fuzzyrl.agents import AGENTS
from fuzzyrl.io.atomic import atomic_write
from fuzzyrl.io.yaml_io import load_rulebase
from fuzzyrl.train.callbacks import FunctionCallback
from fuzzyrl.train.curves import curve_stats
from fuzzyrl.train.experiment import agent_spaces
from fuzzyrl.train.loop import Loop, learn

Curves = tuple[list[float], list[float]]
RULEBASES = Path(__file__).resolve().parents[1] / "fuzzyrl" / "rulebases"
PARTS = ("task_a", "task_b", "lbf", "fuzzy", "shaping", "variants")
#: LBF 8x8-2p-2f with the report's agents (levels 1 and 2) and rewards of its mixed setting.
LBF = {"min_player_level": [1, 2], "max_player_level": [1, 2]}
MIXED_REWARDS = {"reward_scale": 100.0, "move_penalty": 1.0, "stay_penalty": 1.0}
#: fuzzyrl's independent DQNs on LBF. The report states Adam, the squared TD error, a FIFO replay
#: memory, a target network copied "every C steps", ε-greedy from 1, and that a learning rate of
#: 0.005 fails; every number it leaves open is its authors' code's (the repository its appendix C
#: links, MahirPokar/Third_year_MARL_project: its agent and DQN scripts): one hidden layer of
#: 128, Adam 1e-4, γ 0.999, 10 000 transitions of memory, learning from 5 000 on, a minibatch of
#: 32 every transition, the target copied every 1 000 updates, ε falling by 2.5e-6 a step to 0.1.
DQN_LBF = {
    "learning_rate": 0.0001,
    "discount": 0.999,
    "hidden": [128],
    "buffer_size": 10_000,
    "batch_size": 32,
    "learning_starts": 5000,
    "train_frequency": 1,
    "target_update_interval": 1000,
    "min_exploration": 0.1,
}
#: env steps the authors' ε takes from 1 to 0.1 (2.5e-6 a step).
AUTHORS_EXPLORATION_STEPS = 360_000


def dqn_lbf(steps: int, **changes: Any) -> dict[str, Any]:
    """:data:`DQN_LBF` on a budget of ``steps`` env steps: ε falls over the authors' 360 000
    steps, or over the first half of a budget too short for them [ours]."""
    return {
        **DQN_LBF,
        "exploration_steps": min(AUTHORS_EXPLORATION_STEPS, steps // 2),
        **changes,
    }


#: fuzzyrl's fuzzy agents on LBF over the shipped perception rulebase: FQL with parameter
#: sharing from equal candidates (ours), and the rulebase as written (the hand-written agent).
FQL_LBF = {"discount": 0.95, "learning_rate": 0.01, "trace_decay": 0.8, "epsilon": 0.3}
PERCEPTION_LBF = {
    "written_start": 1.0,
    "learning_rate": 0.0,
    "epsilon": 0.0,
    "min_exploration": 0.0,
}
TABULAR = {"discount": 0.99, "learning_rate": 0.1, "epsilon": 1.0, "min_exploration": 0.01}


# -- task (a) ------------------------------------------------------------------------------------
def greedy_excess_steps(agent: Any, env: Any, starts: int = 200) -> float:
    """Mean steps beyond the shortest path of the greedy policy over fixed starts."""
    excess = []
    for k in range(starts):
        obs, info = env.reset(seed=1_000_000 + k)
        steps, done = 0, False
        while not done:
            obs, _, terminated, truncated, _ = env.step(agent.predict(obs))
            steps += 1
            done = terminated or truncated
        excess.append(steps - info["shortest_path"])
    return float(np.mean(excess))


def task_a(seeds: int, episodes: int) -> tuple[dict[str, Any], dict[str, list[list[float]]]]:
    env = gym.make("fuzzyrl/GridItem-v0").unwrapped
    out: dict[str, Any] = {"steps_to_item": {}, "greedy_excess_steps": {}}
    curves = {}
    for label, name in (("q", "q_learning"), ("sarsa", "sarsa")):
        cls = AGENTS[name]
        config = cls.config_class.from_dict({**TABULAR, "bins": 15, "exploration_decay": 0.995})
        lengths, final, excess = [], [], []
        for seed in range(seeds):
            agent = cls(env.observation_space, env.action_space, seed=seed, config=config)
            records = learn(agent, env, total_episodes=episodes, progress_bar=False)
            print(f"task (a) {label} seed {seed}: done", flush=True)
            run = [float(r.length) for r in records]
            lengths.append(run)
            final.append(float(np.mean(run[-100:])))
            excess.append(greedy_excess_steps(agent, env))
        out["steps_to_item"][label] = final
        out["greedy_excess_steps"][label] = excess
        curves[label] = lengths
    probe = gym.make("fuzzyrl/GridItem-v0").unwrapped
    out["mean_shortest_path"] = float(
        np.mean([probe.reset(seed=s)[1]["shortest_path"] for s in range(10_000)])
    )
    return out, curves


# -- task (b) ------------------------------------------------------------------------------------
def task_b(seeds: int, episodes: int, state: str) -> tuple[dict[str, Any], dict[str, Any]]:
    env = joint_item_v0.parallel_env(state=state)
    obs_space, act_space = agent_spaces(env)
    out: dict[str, Any] = {}
    curves = {}
    for name in ("team_q", "independent_q"):
        cls = AGENTS[name]
        config = cls.config_class.from_dict({**TABULAR, "exploration_decay": 0.999})
        success, length, runs = [], [], []
        for seed in range(seeds):
            agent = cls(obs_space, act_space, seed=seed, config=config)
            records = learn(agent, env, total_episodes=episodes, progress_bar=False)
            runs.append([float(r.length) for r in records])
            success.append(float(np.mean([r.terminated for r in records[-500:]])))
            length.append(float(np.mean([r.length for r in records[-500:]])))
        out[name] = {"collected_fraction_last_500": success, "mean_length_last_500": length}
        curves[name] = runs
    return out, curves


# -- LBF -------------------------------------------------------------------------------------
def evaluate(policy: Callable[[dict[str, Any]], dict[str, int]], env: Any, episodes: int) -> float:
    """Mean return in the package's reward (summed over agents) of a greedy policy."""
    total = 0.0
    for k in range(episodes):
        obs, _ = env.reset(seed=2_000_000 + k)
        while env.agents:
            obs, *_ = env.step(policy(obs))
        total += env.lbf_return
    return total / episodes


def random_return(env_kwargs: dict[str, Any], episodes: int = 200) -> float:
    """Mean return in the package's reward of a uniformly random policy (seeded)."""
    env = lbforaging_v0.parallel_env(**env_kwargs)
    rng = np.random.default_rng(0)
    return evaluate(lambda obs: {a: int(rng.integers(6)) for a in obs}, env, episodes)


def train_fuzzyrl(
    name: str,
    config: dict[str, Any],
    env_kwargs: dict[str, Any],
    seed: int,
    steps: int,
    every: int,
    rulebase: str | None = None,
) -> Curves:
    env = lbforaging_v0.parallel_env(**env_kwargs)
    eval_env = lbforaging_v0.parallel_env(**{**env_kwargs, "shaping": False})
    obs_space, act_space = agent_spaces(env)
    cls = AGENTS[name]
    rb = None if rulebase is None else load_rulebase(RULEBASES / rulebase)
    agent = cls.build(
        obs_space, act_space, seed=seed, config=cls.config_class.from_dict(config), rulebase=rb
    )
    loop = Loop(agent, env)
    curve: list[float] = []
    training: list[float] = []  # every training episode's return in the package's reward
    record = FunctionCallback(lambda state, rec: training.append(env.lbf_return))
    for _ in range(steps // every):
        loop.run(total_steps=every, end_episodes=False, callback=record)
        curve.append(evaluate(lambda o: agent.predict(o), eval_env, 20))
    return curve, training


def train_sb3(algo: str, env_kwargs: dict[str, Any], seed: int, steps: int, every: int) -> Curves:
    """SB3's DQN or PPO, one model for both agents (SuperSuit). The DQN has the settings of
    fuzzyrl's (:func:`dqn_lbf`: network, step size, γ, memory, ε, target) in SB3's units; its loss
    is SB3's (Huber, gradients clipped at norm 10). PPO has SB3's defaults. Neither writes logs."""
    import stable_baselines3 as sb3
    import stable_baselines3.common.callbacks

    from envs.sb3_vec import sb3_vec_env, without_log_files

    env = lbforaging_v0.parallel_env(**env_kwargs)
    eval_env = lbforaging_v0.parallel_env(**{**env_kwargs, "shaping": False})
    venv = sb3_vec_env(env)
    if algo == "dqn":
        # SB3 counts transitions of both agents (two an env step) and its train_freq in vector
        # steps (two transitions each): one gradient step an agent's transition, as fuzzyrl's
        n = len(env.possible_agents)
        c = dqn_lbf(steps)
        model = sb3.DQN(
            "MlpPolicy",
            venv,
            seed=seed,
            policy_kwargs={"net_arch": [int(h) for h in c["hidden"]]},
            learning_rate=c["learning_rate"],
            gamma=c["discount"],
            buffer_size=n * c["buffer_size"],
            learning_starts=n * c["learning_starts"],
            batch_size=c["batch_size"],
            target_update_interval=n * c["target_update_interval"],
            exploration_fraction=c["exploration_steps"] / steps,
            exploration_final_eps=c["min_exploration"],
            train_freq=c["train_frequency"],
            gradient_steps=n,
            device="cpu",
        )
    else:
        model = sb3.PPO("MlpPolicy", venv, seed=seed, device="cpu")
    without_log_files(model)
    agents = env.possible_agents

    def policy(obs: dict[str, Any]) -> dict[str, int]:
        acts, _ = model.predict(np.stack([obs[a] for a in agents]), deterministic=True)
        return {a: int(x) for a, x in zip(agents, acts, strict=True)}

    class Evaluate(sb3.common.callbacks.BaseCallback):
        """Every ``every`` env steps (``len(agents)`` agent-steps each), the greedy return; every
        training episode's return in the package's reward (its agents end together)."""

        def _on_step(self) -> bool:
            nonlocal episode
            episode += sum(info["lbf_reward"] for info in self.locals["infos"])
            if self.locals["dones"][0]:
                training.append(episode)
                episode = 0.0
            due = self.num_timesteps % (every * len(agents)) == 0
            if due and len(curve) < steps // every:  # (PPO rounds the budget up to rollouts)
                curve.append(evaluate(policy, eval_env, 20))
            return True

    curve: list[float] = []
    training: list[float] = []
    episode = 0.0
    # one learn call: SB3's schedules (ε, learning rate) run over the whole budget
    model.learn(steps * len(agents), callback=Evaluate())
    return curve, training


#: a run of one LBF learner on one seed: its curve (the greedy return every ``every`` steps) and
#: every training episode's return (the package's reward, summed over the agents).
Run = Callable[[int], "Curves"]


def lbf_runs(parts: list[str], steps: int, every: int) -> dict[tuple[str, str], Run]:
    """The LBF runs of the parts asked for, by (results.json key, learner)."""
    mixed = {**LBF, **MIXED_REWARDS}
    coop = {**LBF, "force_coop": True}
    dqn_config = dqn_lbf(steps)
    naive = {**dqn_config, "replay": False, "target_update_interval": 0}
    rb = "lbf_perception.yaml"

    def dqn(config: dict[str, Any], env_kwargs: dict[str, Any]) -> Run:
        return lambda s: train_fuzzyrl("independent_dqn", config, env_kwargs, s, steps, every)

    def fql(config: dict[str, Any]) -> Run:
        return lambda s: train_fuzzyrl("lbf_fql", config, mixed, s, steps, every, rb)

    def sb3(algo: str) -> Run:
        return lambda s: train_sb3(algo, mixed, s, steps, every)

    runs: dict[str, dict[tuple[str, str], Run]] = {
        "lbf": {
            ("final_return", "dqn"): dqn(dqn_config, mixed),
            ("final_return", "sb3_dqn"): sb3("dqn"),
            ("final_return", "sb3_ppo"): sb3("ppo"),
        },
        "fuzzy": {
            ("final_return", "fql"): fql(FQL_LBF),
            ("final_return", "perception"): fql(PERCEPTION_LBF),
        },
        # forced cooperation (every food at the agents' summed level)
        "shaping": {
            ("shaping", "with"): dqn(dqn_config, {**coop, "shaping": True}),
            ("shaping", "without"): dqn(dqn_config, {**coop, **MIXED_REWARDS}),
        },
        # the report's failing DQNs: learning rate 0.005 (figure 11), the naive DQN (figure 9)
        "variants": {
            ("dqn_variants", "lr_0.005"): dqn({**dqn_config, "learning_rate": 0.005}, mixed),
            ("dqn_variants", "naive"): dqn(naive, mixed),
        },
    }
    return {k: run for part in PARTS if part in parts for k, run in runs.get(part, {}).items()}


def curve_name(key: str, label: str) -> tuple[str, str]:
    """Where a run's curves go in curves.json: (group, name)."""
    if key == "shaping":
        return "shaping", label
    return "lbf", f"dqn_{label}" if key == "dqn_variants" else label


def row_name(key: str, label: str) -> str:
    """A run's row in the table (and key in ``training_return``)."""
    group, name = curve_name(key, label)
    return f"forced_coop_{name}_shaping" if group == "shaping" else name


# -- output ----------------------------------------------------------------------------------
def plot(
    curves: dict[str, list[list[float]]], x: np.ndarray | None, path: Path, ylabel: str
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    for label, runs in curves.items():
        median, q1, q3 = curve_stats(runs)
        xs = np.arange(1, len(median) + 1) if x is None else x[: len(median)]
        ax.plot(xs, median, label=f"{label} (median of {len(runs)})")
        ax.fill_between(xs, q1, q3, alpha=0.2)
    ax.set_xlabel("episode" if x is None else "environment steps")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write(path, buf.getvalue())


def steps_to_reach(curve: np.ndarray, x: np.ndarray, level: float) -> int | None:
    hit = np.flatnonzero(curve >= level)
    return int(x[hit[0]]) if hit.size else None


def table(
    finals: dict[str, list[float]],
    training: dict[str, list[float]],
    lbf_curves: dict[str, Any],
    x: np.ndarray,
) -> str:
    """Per learner: the final greedy return over seeds, the env steps at which the median curve
    first reaches the report's 0.8 and 90 % of its own final median, and the mean return of the
    last 100 training episodes (the report's measure)."""
    lines = [
        "| learner | seeds | final greedy return (median [IQR]) | env steps to 0.8 (median "
        "curve) | env steps to 90 % of its final median | last 100 training episodes "
        "(median [IQR]) |",
        "|---|---|---|---|---|---|",
    ]

    def shown(n: int | None) -> str:
        return "not reached" if n is None else str(n)

    for label, runs in lbf_curves.items():
        median = curve_stats(runs)[0]
        q1, med, q3 = np.percentile(finals[label], [25, 50, 75])
        own = steps_to_reach(median, x, 0.9 * median[-1]) if median[-1] > 0 else None
        t1, tm, t3 = np.percentile(training[label], [25, 50, 75])
        lines.append(
            f"| {label} | {len(runs)} | {med:.3f} [{q1:.3f}, {q3:.3f}] "
            f"| {shown(steps_to_reach(median, x, 0.8))} | {shown(own)} "
            f"| {tm:.3f} [{t1:.3f}, {t3:.3f}] |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--out", type=Path, default=Path("runs/lbforaging"))
    parser.add_argument("--parts", nargs="+", choices=PARTS, default=list(PARTS))
    parser.add_argument("--lbf-seeds", type=int, help="seeds of the LBF parts (default --seeds)")
    parser.add_argument("--episodes-a", type=int, default=1500)
    parser.add_argument("--episodes-b", type=int, default=3000)
    parser.add_argument("--state-b", choices=joint_item_v0.STATES, default="offsets")
    parser.add_argument("--steps", type=int, default=30_000, help="env steps of an LBF run")
    parser.add_argument("--eval-every", type=int, default=5000)
    parser.add_argument(
        "--learners",
        help="comma-separated rows of the LBF table to run (default: every row of --parts), "
        "e.g. dqn,dqn_lr_0.005",
    )
    args = parser.parse_args(argv)
    runs = lbf_runs(args.parts, args.steps, args.eval_every)
    if args.learners:
        wanted = set(args.learners.split(","))
        rows = {row_name(*k) for k in runs}
        if wanted - rows:
            parser.error(
                f"--learners: no row {', '.join(sorted(wanted - rows))} in --parts' LBF runs "
                f"({', '.join(sorted(rows))})"
            )
        runs = {k: run for k, run in runs.items() if row_name(*k) in wanted}
    import torch

    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    path, curves_path = args.out / "results.json", args.out / "curves.json"
    results: dict[str, Any] = json.loads(path.read_text()) if path.exists() else {}
    curves: dict[str, Any] = json.loads(curves_path.read_text()) if curves_path.exists() else {}
    lbf_seeds = args.lbf_seeds or args.seeds
    budgets = results.setdefault("budgets", {})
    x = args.eval_every * np.arange(1, args.steps // args.eval_every + 1)
    if "task_a" in args.parts:
        out, curves["task_a"] = task_a(args.seeds, args.episodes_a)
        results.update(out)
        budgets["task_a"] = {"episodes": args.episodes_a, "seeds": args.seeds}
        plot(curves["task_a"], None, args.out / "task_a_steps.png", "steps to the item")
    if "task_b" in args.parts:
        results["joint_item"], curves["task_b"] = task_b(args.seeds, args.episodes_b, args.state_b)
        budgets["task_b"] = {
            "episodes": args.episodes_b,
            "seeds": args.seeds,
            "state": args.state_b,
        }
        plot(curves["task_b"], None, args.out / "task_b_length.png", "episode length")
    if "lbf" in args.parts:
        results["reference_return"] = {
            "random": random_return(LBF),
            "random_forced_coop": random_return({**LBF, "force_coop": True}),
        }
    for key, label in runs:  # a rerun replaces a learner's seeds
        results.setdefault(key, {})[label] = []
        results.setdefault("training_return", {})[row_name(key, label)] = []
        group, name = curve_name(key, label)
        curves.setdefault(group, {})[name] = []
        curves.setdefault("training", {})[row_name(key, label)] = []
        results.setdefault("cpu_seconds", {})[row_name(key, label)] = []
    for seed in range(lbf_seeds if runs else 0):  # seed by seed: a cut-short job has every
        for (key, label), run in runs.items():  # learner's first seeds, all saved
            cpu = time.process_time()
            curve, training = run(seed)
            cpu = time.process_time() - cpu
            last = float(np.mean(training[-100:]))
            row = row_name(key, label)
            results["cpu_seconds"].setdefault(row, []).append(cpu)
            print(
                f"{row} seed {seed}: {[round(v, 3) for v in curve]}, training {last:.3f}, "
                f"{cpu:.0f} s CPU",
                flush=True,
            )
            results[key][label].append(curve[-1])
            results["training_return"][row].append(last)
            group, name = curve_name(key, label)
            curves[group][name].append(curve)
            curves["training"][row].append(training)
        budgets["lbf"] = {"env_steps": args.steps, "seeds": seed + 1, "eval_every": args.eval_every}
        save(args.out, results, curves, x)
    save(args.out, results, curves, x)
    print(json.dumps({k: v for k, v in results.items() if k != "budgets"}, indent=1))


def save(out: Path, results: dict[str, Any], curves: dict[str, Any], x: np.ndarray) -> None:
    """results.json, curves.json, the LBF table and plots of what has been run so far."""
    atomic_write(out / "results.json", json.dumps(results, indent=1).encode())
    atomic_write(out / "curves.json", json.dumps(curves).encode())
    lbf_curves = {k: v for k, v in curves.get("lbf", {}).items() if v}
    shaping_curves = {k: v for k, v in curves.get("shaping", {}).items() if v}
    if lbf_curves:
        plot(lbf_curves, x, out / "lbf_return.png", "greedy return (package's reward)")
    if shaping_curves:
        plot(shaping_curves, x, out / "shaping_return.png", "greedy return, forced coop")
    finals = {}
    for key, prefix in (("final_return", ""), ("dqn_variants", "dqn_")):
        finals.update({f"{prefix}{k}": v for k, v in results.get(key, {}).items()})
    all_curves = dict(lbf_curves)
    for k, v in shaping_curves.items():
        all_curves[f"forced_coop_{k}_shaping"] = v
        finals[f"forced_coop_{k}_shaping"] = results["shaping"][k]
    if all_curves:
        text = table(finals, results["training_return"], all_curves, x)
        atomic_write(out / "results.md", text.encode())


if __name__ == "__main__":
    main()
