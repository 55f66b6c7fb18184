"""Repeated matrix games: who finds the optimum of the climbing and penalty games, and minimax-Q.

Cooperative games (Claus & Boutilier 1998's climbing game and penalty game with k = −100):
every seed trains each learner — independent Q-learners, team Q (random tie-break, and with
the lexicographic convention), distributed Q (Lauer & Riedmiller 2000) and joint-action
learners — for ``--rounds`` rounds (episodes of ``--episode-rounds``; γ = 0, the stage game
repeated), then plays ``--test-rounds`` greedy rounds (no exploration, no learning). A seed
*reaches the optimal joint action* when every test round plays one (the penalty game has two:
(a, a) and (c, c)). Every seed plays the table with each player's actions in an order drawn
from the seed (ours), so that no order — the convention's lexicographic one, the lowest index
that ``argmax`` returns on ties — puts the optimum first in every run: (a, a) is the optimum
and first in the published tables. The frequencies are reported in the published labels.

Zero-sum games (matching pennies, rock-paper-scissors): minimax-Q (Littman 1994) plays both
players; its error is the largest ``|h_i(a) − 1/|A||`` over players, actions and seeds, and the
largest ``|V_i|`` is reported beside it.

Exploration (ours, the same for every seed): the ε-greedy learners (independent Q, team Q,
distributed Q) start at ε = 0.5, multiplied by 0.98 after every episode; the JALs explore by
Boltzmann on their expected values (Claus & Boutilier's choice) from T = 10, multiplied by 0.97
an episode; α = 0.1 for the Q-learners; minimax-Q keeps Littman's ε = 0.2 and α = 1 decaying.

Writes to ``--out``:

* ``results.json`` — ``optimal_joint_action_fraction`` {game: {learner: fraction of seeds}}
  (``team_q_convention`` and ``team_q_alpha1`` — random tie-break, α = 1 — beside the four of
  the issue) and ``minimax_policy_error`` {game:
  max |policy − equilibrium|}, plus ``minimax_value_error`` {game: max |V|} and the settings;
* ``results.md`` — the table; ``joint_actions.png`` — the joint actions' frequencies over the
  training rounds (the mean over seeds, in windows of ``--window`` rounds)::

    python examples/matrix_games.py --seeds 20 --out runs/matrix_games
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from envs import matrix_game_v0
from fuzzyrl.agents import AGENTS
from fuzzyrl.agents.base import Learner
from fuzzyrl.train.experiment import agent_spaces
from fuzzyrl.train.loop import learn

COOPERATIVE = ("climbing", "penalty")
ZERO_SUM = ("matching_pennies", "rock_paper_scissors")
#: the optimal joint actions (action indices) of the cooperative games.
OPTIMA = {"climbing": {(0, 0)}, "penalty": {(0, 0), (2, 2)}}
_EPSILON = {"epsilon": 0.5, "exploration_decay": 0.98, "learning_rate": 0.1}
#: learner label → (registry name, config) of the cooperative runs.
LEARNERS: dict[str, tuple[str, dict[str, Any]]] = {
    "independent_q": ("independent_q", _EPSILON),
    "team_q": ("team_q", _EPSILON),
    "team_q_convention": ("team_q", {**_EPSILON, "tie_break": "convention"}),
    # α = 1: Q(u) is u's last payoff, so the penalty game's two optima tie exactly
    "team_q_alpha1": ("team_q", {**_EPSILON, "learning_rate": 1.0}),
    "distributed_q": ("distributed_q", {"epsilon": 0.5, "exploration_decay": 0.98}),
    "jal": (
        "jal",
        {
            "exploration": "boltzmann",
            "temperature": 10.0,
            "exploration_decay": 0.97,
            "learning_rate": 0.1,
        },
    ),
}


class JointActionRecorder:
    """A PettingZoo parallel env that records every joint action stepped (the rest delegated)."""

    def __init__(self, env: Any):
        self.env = env
        self.joint: list[tuple[int, ...]] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)

    def step(self, actions: dict[str, Any]) -> Any:
        self.joint.append(tuple(int(actions[a]) for a in self.env.possible_agents))
        return self.env.step(actions)


def build(name: str, env: Any, seed: int, config: dict[str, Any]) -> Learner:
    cls = AGENTS[name]
    return cls.build(*agent_spaces(env), seed, cls.config_class.from_dict(config))


def shuffled(game: str, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The game's table with each player's actions in an order drawn from ``seed``, and the
    orders: ``order[i, a]`` is the published action that player i's action a stands for."""
    payoffs = matrix_game_v0.builtin_game(game).payoffs
    rng = np.random.default_rng([seed, 16])
    order = np.stack([rng.permutation(n) for n in payoffs.shape[1:]])
    return payoffs[:, order[0]][:, :, order[1]], order


def cooperative_run(
    game: str, label: str, seed: int, args: argparse.Namespace
) -> tuple[bool, list[tuple[int, ...]]]:
    """Train one learner on one game; whether its greedy test rounds are all optimal, and the
    joint actions of training (in the published labels)."""
    name, config = LEARNERS[label]
    payoffs, order = shuffled(game, seed)
    env = JointActionRecorder(
        matrix_game_v0.parallel_env(payoffs=payoffs, rounds=args.episode_rounds)
    )
    learner = build(name, env, seed, {"discount": 0.0, **config})
    learn(learner, env, total_steps=args.rounds, progress_bar=False)
    obs = {a: 0 for a in env.possible_agents}
    tests = [learner.predict(obs, deterministic=True) for _ in range(args.test_rounds)]
    published = [(int(order[0, u[0]]), int(order[1, u[1]])) for u in env.joint]
    plays = [(int(order[0, t["player_0"]]), int(order[1, t["player_1"]])) for t in tests]
    return all(u in OPTIMA[game] for u in plays), published


def minimax_run(game: str, seed: int, args: argparse.Namespace) -> tuple[float, float]:
    """Train minimax-Q on a zero-sum game; its largest policy and value errors."""
    env = matrix_game_v0.parallel_env(game=game, rounds=args.episode_rounds)
    learner = build("minimax_q", env, seed, {"discount": 0.0})
    learn(learner, env, total_steps=args.minimax_rounds, progress_bar=False)
    policy = max(float(np.abs(p[0] - 1.0 / p.shape[1]).max()) for p in learner.policy.values())
    value = max(abs(float(v[0])) for v in learner.V.values())
    return policy, value


def frequencies(joint: list[list[tuple[int, ...]]], window: int) -> np.ndarray:
    """``[n_windows, 9]``: each joint action's frequency a window of rounds, over the seeds."""
    codes = np.array([[3 * a + b for a, b in run] for run in joint])  # [seeds, rounds]
    n = codes.shape[1] // window
    counts = np.stack(
        [(codes[:, : n * window] == c).reshape(len(codes), n, window) for c in range(9)]
    )
    return counts.mean(axis=(1, 3)).T


def plot(curves: dict[str, dict[str, np.ndarray]], window: int, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = "abc"
    games, labels = list(curves), list(next(iter(curves.values())))
    fig, axes = plt.subplots(
        len(games), len(labels), figsize=(3.2 * len(labels), 2.8 * len(games)), sharey=True
    )
    for g, game in enumerate(games):
        for j, label in enumerate(labels):
            ax = axes[g, j]
            f = curves[game][label]
            x = (np.arange(len(f)) + 0.5) * window
            for c in range(9):
                joint = (c // 3, c % 3)
                if f[:, c].max() < 0.15:
                    continue
                style = "-" if joint in OPTIMA[game] else "--"
                ax.plot(x, f[:, c], style, label=f"({names[joint[0]]}, {names[joint[1]]})")
            ax.set_title(f"{game}: {label}", fontsize=9)
            ax.set_ylim(0, 1)
            ax.legend(fontsize=6, loc="upper left")
            if g == len(games) - 1:
                ax.set_xlabel("training round")
        axes[g, 0].set_ylabel("joint-action frequency")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(results: dict[str, Any], seeds: int) -> str:
    labels = list(LEARNERS)
    lines = [
        f"Optimal joint action reached (fraction of {seeds} seeds):",
        "",
        "| game | " + " | ".join(labels) + " |",
        "|---|" + "---|" * len(labels),
    ]
    for game, row in results["optimal_joint_action_fraction"].items():
        lines.append(f"| {game} | " + " | ".join(f"{row[k]:.2f}" for k in labels) + " |")
    lines += ["", "Minimax-Q (max over players, actions and seeds):", ""]
    lines += ["| game | max abs(policy − uniform) | max abs(V) |", "|---|---|---|"]
    for game in ZERO_SUM:
        lines.append(
            f"| {game} | {results['minimax_policy_error'][game]:.2g} | "
            f"{results['minimax_value_error'][game]:.2g} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    assert __doc__ is not None
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=5000, help="training rounds a seed")
    parser.add_argument("--episode-rounds", type=int, default=30, help="rounds an episode")
    parser.add_argument("--test-rounds", type=int, default=20)
    parser.add_argument("--minimax-rounds", type=int, default=300)
    parser.add_argument("--window", type=int, default=100, help="rounds a frequency window")
    parser.add_argument("--out", type=Path, default=Path("runs/matrix_games"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    fractions: dict[str, dict[str, float]] = {}
    curves: dict[str, dict[str, np.ndarray]] = {}
    for game in COOPERATIVE:
        fractions[game], curves[game] = {}, {}
        for label in LEARNERS:
            runs = [cooperative_run(game, label, s, args) for s in range(args.seeds)]
            fractions[game][label] = sum(ok for ok, _ in runs) / args.seeds
            curves[game][label] = frequencies([joint for _, joint in runs], args.window)
            print(f"{game:8s} {label:18s} optimal in {fractions[game][label]:.2f} of the seeds")
    policy_error, value_error = {}, {}
    for game in ZERO_SUM:
        errors = [minimax_run(game, s, args) for s in range(args.seeds)]
        policy_error[game] = max(p for p, _ in errors)
        value_error[game] = max(v for _, v in errors)
        print(
            f"{game}: minimax-Q policy error {policy_error[game]:.3g}, "
            f"value {value_error[game]:.3g}"
        )
    results = {
        "optimal_joint_action_fraction": fractions,
        "minimax_policy_error": policy_error,
        "minimax_value_error": value_error,
        "settings": {**vars(args), "out": str(args.out), "learners": LEARNERS},
    }
    (args.out / "results.json").write_text(json.dumps(results, indent=1))
    (args.out / "results.md").write_text(table(results, args.seeds))
    plot(curves, args.window, args.out / "joint_actions.png")
    print(f"wrote {args.out / 'results.json'}")


if __name__ == "__main__":
    main()
