"""Littman's (1994) soccer: minimax-Q and independent Q-learning, each trained against a random
opponent and against itself, each tested against a random opponent, a hand-built one and its
own best-response challenger (the shape of Littman's Table 1).

Per seed, four players A are trained for ``--steps`` steps — MR (minimax-Q against a random B),
MM (minimax-Q for both players), QR and QQ (independent Q-learners, likewise) — and frozen.
Each frozen A then plays ``--test-steps`` steps against a uniformly random B, against the
hand-built B of ``envs.soccer_v0`` and against its challenger: a Q-learner B trained for
``--challenger-steps`` steps against the frozen A (``fuzzyrl.train.games.best_response``).
A's win rate is the fraction of the games completed in the test steps that A won (a game
without a goal in ``--max-steps`` steps is a draw; with ``--draw-probability 0.1`` every step
also ends the game in a draw with probability 0.1, in training and in the tests, as Littman's
game does — ours by default is the step limit alone). Shapley's value iteration gives the game's
exact value of the start state with the ball at A, beside minimax-Q's learned V_A there.

Settings (Littman's unless marked ours): γ = 0.9; minimax-Q's α from 1 decayed to 0.01 over the
training steps (his 0.9999954 a step scaled to our budget), ε = 0.2, Q = V = 1 at the start;
the Q-learners' ε = 0.2, α = 0.3 constant, Q = 0 (ours: fuzzyrl's Q-learning has no α decay);
the challengers are the same Q-learners; minimax-Q is tested drawing from its mixed policy,
the Q-learners greedily.

Writes to ``--out``: ``results.json`` (``win_rate_vs_challenger`` = {"minimax_q": [MM a seed],
"independent_q": [QQ a seed]}, ``state_value`` = {"shapley": v, "minimax_q": [MM's V a seed]},
``minimax_q_untouched_q_fraction`` (a seed: the share of MM's Q_A entries training never
moved from their initial value), ``cpu_seconds`` (a seed) and ``table``: every trained
player's win rate against each opponent a seed, the games completed, those decided by a goal
and A's share of them (:data:`TEST_KEYS`), the settings; both files are
rewritten after every seed), ``results.md`` (the table beside Littman's),
``learning_curves.png`` (A's and B's return an episode during training: the median and
interquartile range over the seeds, in windows of episodes) and ``frames/`` (an rgb_array
episode of MM's players)::

    python examples/soccer.py --seeds 5 --out runs/soccer

``--first-seed K`` runs seeds K … K + N − 1, so that a long run can be split over processes
(each list in ``results.json`` is one entry a seed, in the order of its ``seeds``).
``--players MM QQ`` trains only the two players whose numbers ``results.json``'s keys hold
(half the CPU: MR costs what MM does).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from envs import soccer_v0
from envs.baselines import random_policy
from fuzzyrl.agents.game_planning import shapley_value_iteration
from fuzzyrl.agents.independent_q import IndependentQ, IndependentQConfig
from fuzzyrl.agents.minimax_q import MinimaxQ, MinimaxQConfig
from fuzzyrl.io.atomic import atomic_write
from fuzzyrl.train.curves import curve_stats
from fuzzyrl.train.experiment import agent_spaces
from fuzzyrl.train.games import Lineup, best_response, empirical_payoff, frozen
from fuzzyrl.train.loop import learn

#: the trained players: (label, learner, trained against).
PLAYERS = (
    ("MR", "minimax_q", "random"),
    ("MM", "minimax_q", "self"),
    ("QR", "independent_q", "random"),
    ("QQ", "independent_q", "self"),
)
OPPONENTS = ("random", "hand-built", "challenger")
#: Littman (1994), Table 1: % of games won by A, and games completed in 100 000 test steps
#: (docs/results.md says which entries were checked against a second source).
LITTMAN = {
    "MR": {"random": (99.3, 6500), "hand-built": (48.1, 4300), "challenger": (35.0, 4300)},
    "MM": {"random": (99.3, 7200), "hand-built": (53.7, 5300), "challenger": (37.5, 4400)},
    "QR": {"random": (99.4, 11300), "hand-built": (26.1, 14300), "challenger": (0.0, 5500)},
    "QQ": {"random": (99.5, 8600), "hand-built": (76.3, 3300), "challenger": (0.0, 1200)},
}
Q_CONFIG = {"discount": 0.9, "learning_rate": 0.3, "epsilon": 0.2}
#: what a test measures against each opponent: A's share of the games completed that it won, the
#: games completed, those of them decided by a goal (not a draw), and A's share of those.
TEST_KEYS = ("win_rate", "games", "decided", "won_of_decided")


def make_env(args: argparse.Namespace, render: bool = False) -> Any:
    return soccer_v0.parallel_env(
        max_steps=args.max_steps,
        draw_probability=args.draw_probability,
        render_mode="rgb_array" if render else None,
    )


def train(learner_name: str, against: str, seed: int, args: argparse.Namespace) -> tuple[Any, list]:
    """One trained learner (both players' tables) and its training records."""
    env = make_env(args)
    spaces = agent_spaces(env)
    if learner_name == "minimax_q":
        decay = 0.01 ** (1.0 / args.steps)
        learner: Any = MinimaxQ(*spaces, seed, MinimaxQConfig(learning_rate_decay=decay))
    else:
        learner = IndependentQ(*spaces, seed, IndependentQConfig(**Q_CONFIG))
    trainee: Any = learner
    if against == "random":
        trainee = Lineup(*spaces, {"B": random_policy(env.action_space("B"))}, learner, seed)
    records = learn(trainee, env, total_steps=args.steps, progress_bar=False)
    return learner, records


def test(learner: Any, seed: int, args: argparse.Namespace) -> dict[str, tuple[Any, ...]]:
    """Against each opponent, what the frozen A's tests measure (:data:`TEST_KEYS`)."""
    env = make_env(args)
    a = frozen(learner, "A", deterministic=True)
    challenger = best_response(
        env,
        {"A": a},
        "B",
        args.challenger_steps,
        config=IndependentQConfig(**Q_CONFIG),
        seed=seed + 1000,
    )
    opponents = {
        "random": random_policy(env.action_space("B")),
        "hand-built": soccer_v0.hand_built_policy("B"),
        "challenger": frozen(challenger, "B"),
    }
    out = {}
    for name, b in opponents.items():
        pay = empirical_payoff(env, {"A": a, "B": b}, steps=args.test_steps, seed=seed)
        decided = 1.0 - pay.draws
        won_of_decided = pay.wins["A"] / decided if decided else 0.0
        out[name] = (pay.wins["A"], pay.episodes, round(pay.episodes * decided), won_of_decided)
    return out


def windowed(records: list, agent: str, window: int) -> np.ndarray:
    returns = np.array([r.agent_returns[agent] for r in records if not r.budget])
    n = len(returns) // window
    return returns[: n * window].reshape(n, window).mean(axis=1)


def plot_curves(curves: dict[str, dict[str, list[np.ndarray]]], window: int, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        1, len(curves), figsize=(3.4 * len(curves), 3.0), sharey=True, squeeze=False
    )
    axes = axes[0]
    for ax, (label, by_agent) in zip(axes, curves.items(), strict=True):
        for agent, colour in (("A", "tab:red"), ("B", "tab:blue")):
            median, q1, q3 = curve_stats(by_agent[agent])
            x = (np.arange(len(median)) + 0.5) * window
            ax.plot(x, median, color=colour, label=f"{agent} (median)")
            ax.fill_between(x, q1, q3, color=colour, alpha=0.2)
        ax.set_title(label)
        ax.set_xlabel("training game")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(f"return a game (mean of {window})")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def save_frames(learner: Any, args: argparse.Namespace, folder: Path) -> int:
    """One episode of the learner's two players, a PNG a step."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    env = make_env(args, render=True)
    obs, _ = env.reset(seed=args.seeds)
    frames = [env.render()]
    while env.agents and len(frames) < 40:
        obs, *_ = env.step(learner.predict(obs, deterministic=True))
        frames.append(env.render())
    for k, frame in enumerate(frames):
        plt.imsave(folder / f"frame_{k:03d}.png", frame)
    return len(frames)


def table(results: dict[str, Any]) -> str:
    lines = [
        "% of games won by A (median over seeds; games completed in the test steps), ours beside "
        "Littman's (1994, Table 1; 100 000 test steps):",
        "",
        "| A | opponent | ours: % won | ours: games (decided by a goal) | ours: % of the decided "
        "won | Littman: % won | Littman: games |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, row in results["table"].items():
        for opponent in OPPONENTS:
            wins = 100 * np.median(row[opponent]["win_rate"])
            games = int(np.median(row[opponent]["games"]))
            decided = int(np.median(row[opponent]["decided"]))
            of_decided = 100 * np.median(row[opponent]["won_of_decided"])
            pub = LITTMAN[label][opponent]
            lines.append(
                f"| {label} | {opponent} | {wins:.1f} | {games} ({decided}) | {of_decided:.1f} | "
                f"{pub[0]} | {pub[1]} |"
            )
    sv = results["state_value"]
    lines += [
        "",
        f"Start state with the ball at A: Shapley's value {sv['shapley']:.4f}; minimax-Q's "
        f"learned V_A (MM) per seed: {', '.join(f'{v:.3f}' for v in sv['minimax_q'])}; "
        "share of MM's Q_A(x, u, o) entries still at their initial value: "
        f"{', '.join(f'{v:.3f}' for v in results['minimax_q_untouched_q_fraction'])}.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    assert __doc__ is not None
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument(
        "--first-seed", type=int, default=0, help="run seeds first-seed … first-seed + seeds − 1"
    )
    parser.add_argument("--steps", type=int, default=20_000, help="training steps a player")
    parser.add_argument("--challenger-steps", type=int, default=20_000)
    parser.add_argument("--test-steps", type=int, default=10_000)
    parser.add_argument("--max-steps", type=int, default=100, help="steps before a draw")
    parser.add_argument(
        "--draw-probability",
        type=float,
        default=0.0,
        help="a step's chance of a draw, in training and tests (Littman: 0.1; default: none)",
    )
    parser.add_argument("--window", type=int, default=50, help="games a curve point")
    parser.add_argument(
        "--players",
        nargs="+",
        choices=[label for label, *_ in PLAYERS],
        default=[label for label, *_ in PLAYERS],
        help="the players A to train (MM and QQ, which results.json's keys need, at least)",
    )
    parser.add_argument("--out", type=Path, default=Path("runs/soccer"))
    args = parser.parse_args(argv)
    if not {"MM", "QQ"} <= set(args.players):
        parser.error("--players must include MM and QQ (results.json's keys are theirs)")
    if not 0.0 <= args.draw_probability < 1.0:
        parser.error(f"--draw-probability must be in [0, 1), got {args.draw_probability}")
    players = [p for p in PLAYERS if p[0] in args.players]
    args.out.mkdir(parents=True, exist_ok=True)

    P, R = soccer_v0.model()
    start = soccer_v0.start_states()[0]
    shapley = float(shapley_value_iteration(P, R[0], 0.9, tol=1e-10).V[start])
    print(f"Shapley's value of the start (ball at A): {shapley:.4f}")

    rows: dict[str, dict[str, dict[str, list[float]]]] = {
        label: {o: {k: [] for k in TEST_KEYS} for o in OPPONENTS} for label, *_ in players
    }
    curves: dict[str, dict[str, list[np.ndarray]]] = {
        label: {"A": [], "B": []} for label, *_ in players
    }
    learned_v: list[float] = []
    untouched: list[float] = []
    cpu: list[float] = []
    mm_last = None
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        seed_began = time.process_time()
        for label, name, against in players:
            began = time.process_time()
            learner, records = train(name, against, seed, args)
            for agent in ("A", "B"):
                curves[label][agent].append(windowed(records, agent, args.window))
            for opponent, measured in test(learner, seed, args).items():
                for key, value in zip(TEST_KEYS, measured, strict=True):
                    rows[label][opponent][key].append(value)
            if label == "MM":
                learned_v.append(float(learner.V["A"][start]))
                # how much of A's table training reached: Q(x, u, o) entries never moved from
                # their initial value (an update towards r + γ V(x') leaves one there only
                # when its target is that value: A's scoring moves)
                untouched.append(float(np.mean(learner.Q["A"] == learner.config.q_init)))
                mm_last = learner
            won = ", ".join(f"{o} {rows[label][o]['win_rate'][-1]:.2f}" for o in OPPONENTS)
            print(f"seed {seed} {label}: A wins {won} ({time.process_time() - began:.0f} s)")
        cpu.append(time.process_time() - seed_began)
        results = {
            "win_rate_vs_challenger": {
                "minimax_q": rows["MM"]["challenger"]["win_rate"],
                "independent_q": rows["QQ"]["challenger"]["win_rate"],
            },
            "state_value": {"shapley": shapley, "minimax_q": learned_v},
            "minimax_q_untouched_q_fraction": untouched,
            "cpu_seconds": cpu,
            "seeds": list(range(args.first_seed, seed + 1)),
            "table": rows,
            "littman": LITTMAN,
            "settings": {**vars(args), "out": str(args.out), "q_learners": Q_CONFIG},
        }
        # after every seed: a run stopped early keeps the seeds it finished
        atomic_write(args.out / "results.json", json.dumps(results, indent=1).encode())
        atomic_write(args.out / "results.md", table(results).encode())
    plot_curves(curves, args.window, args.out / "learning_curves.png")
    n = save_frames(mm_last, args, args.out / "frames")
    print(table(results))
    print(f"wrote {args.out / 'results.json'}, {n} frames")


if __name__ == "__main__":
    main()
