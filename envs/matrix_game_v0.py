"""A repeated matrix game: every round each player picks an action and is paid by a table.

Built-in games (:data:`GAMES`) and any table a user gives (``payoffs``, ``actions``, ``players``:
plain arrays and names; ``fuzzyrl.io.payoff_io`` reads them from a YAML file with located
errors). Sources of the built-in tables:

* ``climbing`` — Claus & Boutilier (1998), "The dynamics of reinforcement learning in cooperative
  multiagent systems", AAAI, Table 3 (the climbing game); common payoff;
* ``penalty`` — the same paper, Table 4 (the penalty game, ``k ≤ 0``; ``k = −100`` here as in the
  paper's runs); common payoff;
* ``prisoners_dilemma`` — temptation 5, reward 3, punishment 1, sucker 0 (Axelrod 1984, *The
  Evolution of Cooperation*; the MARL tutorial names mixed games but gives no table);
* ``matching_pennies`` and ``rock_paper_scissors`` — zero-sum, the winner +1, the loser −1 (the
  textbook tables; the tutorial's competitive tasks ρ₁ = −ρ₂).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from pettingzoo import ParallelEnv

from envs._parallel import ParallelStep, discrete_joint_action

FloatArray = npt.NDArray[np.float64]

__all__ = ["GAMES", "MatrixGameEnv", "MatrixGameTable", "builtin_game", "parallel_env"]


@dataclass(frozen=True)
class MatrixGameTable:
    """A normal-form game: ``payoffs[i, a_1, …, a_n]`` is player i's payoff for the joint action
    ``(a_1, …, a_n)``; ``actions[i]`` names player i's actions."""

    players: tuple[str, ...]
    actions: tuple[tuple[str, ...], ...]
    payoffs: FloatArray

    def __post_init__(self) -> None:
        p = np.asarray(self.payoffs, dtype=np.float64)
        n = len(self.players)
        if n < 2:
            raise ValueError(f"a matrix game needs at least two players, got {n}")
        if len(set(self.players)) != n:
            raise ValueError(f"player names must differ, got {list(self.players)}")
        if len(self.actions) != n:
            raise ValueError(f"{n} players but action names for {len(self.actions)}")
        shape = (n, *(len(a) for a in self.actions))
        if p.shape != shape:
            raise ValueError(f"payoffs must have shape {shape} (player, actions…), got {p.shape}")
        if any(len(a) < 1 or len(set(a)) != len(a) for a in self.actions):
            raise ValueError(f"every player needs distinct action names, got {self.actions}")
        if not np.all(np.isfinite(p)):
            raise ValueError("payoffs must be finite numbers")
        object.__setattr__(self, "payoffs", p)

    @classmethod
    def common(
        cls, table: Any, actions: tuple[tuple[str, ...], ...], players: tuple[str, ...]
    ) -> MatrixGameTable:
        """A cooperative game: every player is paid ``table[a_1, …, a_n]``."""
        t = np.asarray(table, dtype=np.float64)
        return cls(players, actions, np.stack([t] * len(players)))

    @classmethod
    def zero_sum(
        cls, table: Any, actions: tuple[tuple[str, ...], ...], players: tuple[str, ...]
    ) -> MatrixGameTable:
        """A two-player zero-sum game: the first player is paid ``table``, the second −``table``."""
        t = np.asarray(table, dtype=np.float64)
        return cls(players, actions, np.stack([t, -t]))


_TWO = ("player_0", "player_1")


def builtin_game(name: str, k: float = -100.0) -> MatrixGameTable:
    """The built-in game ``name`` (module docstring); ``k`` is the penalty game's penalty."""
    if name == "climbing":
        abc = (("a", "b", "c"),) * 2
        return MatrixGameTable.common([[11, -30, 0], [-30, 7, 6], [0, 0, 5]], abc, _TWO)
    if name == "penalty":
        abc = (("a", "b", "c"),) * 2
        return MatrixGameTable.common([[10, 0, k], [0, 2, 0], [k, 0, 10]], abc, _TWO)
    if name == "prisoners_dilemma":
        cd = (("cooperate", "defect"),) * 2
        row = np.array([[3.0, 0.0], [5.0, 1.0]])
        return MatrixGameTable(_TWO, cd, np.stack([row, row.T]))
    if name == "matching_pennies":
        return MatrixGameTable.zero_sum([[1, -1], [-1, 1]], (("heads", "tails"),) * 2, _TWO)
    if name == "rock_paper_scissors":
        rps = (("rock", "paper", "scissors"),) * 2
        return MatrixGameTable.zero_sum([[0, -1, 1], [1, 0, -1], [-1, 1, 0]], rps, _TWO)
    raise ValueError(f"unknown game '{name}': one of {', '.join(GAMES)}")


#: the built-in games' names.
GAMES = ("climbing", "penalty", "prisoners_dilemma", "matching_pennies", "rock_paper_scissors")


def parallel_env(**kwargs: Any) -> MatrixGameEnv:
    """Create a :class:`MatrixGameEnv` (PettingZoo ``ParallelEnv``); see it for arguments."""
    return MatrixGameEnv(**kwargs)


class MatrixGameEnv(ParallelEnv[str, np.int64, np.int64]):
    """A repeated matrix game as a PettingZoo parallel env.

    ## Description

    A normal-form game played ``rounds`` times: each round (one ``step``) every player picks one
    of its actions at once and player i is paid ``payoffs[i, a_1, …, a_n]``. The game has one
    state: the rounds do not change anything (a stochastic game with a single state, the
    setting of Claus & Boutilier 1998).

    ## Action Space

    ``Discrete(len(actions[i]))`` for player i, its actions in the table's order (named by
    :attr:`action_names`).

    ## Observation Space

    ``Discrete(1)``: the one state, ``0``, every round.

    ## Rewards

    Player i's entry of the table at the joint action.

    ## Starting State

    The one state. Nothing is random: ``reset(seed)`` is accepted (and changes nothing).

    ## Episode End

    No termination; truncation after ``rounds`` rounds (ours: a repeated game has no natural
    end, and the learners bootstrap through a truncation).

    ## Arguments

    | Argument | Default | Description |
    |---|---|---|
    | ``game`` | ``"climbing"`` | a name of :data:`GAMES`, unless ``payoffs`` is given |
    | ``k`` | −100.0 | the penalty of the ``penalty`` game (Claus & Boutilier: k ≤ 0) |
    | ``payoffs`` | None | a user's table ``[n_players, A_1, …, A_n]`` (replaces ``game``) |
    | ``actions`` | None | with ``payoffs``: each player's action names (default ``a0``, ``a1`` …) |
    | ``players`` | None | with ``payoffs``: the player names (default ``player_0`` …) |
    | ``rounds`` | 100 | rounds an episode (ours) |
    """

    metadata = {"render_modes": [], "name": "matrix_game_v0", "is_parallelizable": True}

    def __init__(
        self,
        game: str = "climbing",
        k: float = -100.0,
        payoffs: Any = None,
        actions: Any = None,
        players: Any = None,
        rounds: int = 100,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"unsupported render_mode {render_mode!r} (the game draws nothing)")
        if int(rounds) < 1:
            raise ValueError(f"rounds must be ≥ 1, got {rounds}")
        if payoffs is None:
            table = builtin_game(game, k)
        else:
            p = np.asarray(payoffs, dtype=np.float64)
            if players is None:
                players = tuple(f"player_{i}" for i in range(p.shape[0]))
            if actions is None:
                actions = tuple(tuple(f"a{j}" for j in range(n)) for n in p.shape[1:])
            table = MatrixGameTable(tuple(players), tuple(tuple(a) for a in actions), p)
        self.table = table
        self.payoffs = table.payoffs
        self.action_names = dict(zip(table.players, table.actions, strict=True))
        self.rounds = int(rounds)
        self.render_mode = render_mode
        self.possible_agents = list(table.players)
        self.agents: list[str] = []
        self.round = 0
        self.observation_spaces = {a: spaces.Discrete(1) for a in self.possible_agents}
        self.action_spaces = {
            a: spaces.Discrete(len(names)) for a, names in self.action_names.items()
        }

    def observation_space(self, agent: str) -> spaces.Discrete:
        """``Discrete(1)``: the game's one state."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        """The player's actions."""
        return self.action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.int64], dict[str, dict[str, Any]]]:
        """Start an episode of ``rounds`` rounds (``seed`` changes nothing: no randomness)."""
        self.agents = list(self.possible_agents)
        self.round = 0
        return {a: np.int64(0) for a in self.agents}, {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]) -> ParallelStep[np.int64]:
        """Play one round: every player's action at once (refused before ``reset`` or after
        the last round)."""
        joint = discrete_joint_action(self, actions)
        paid = self.payoffs[(slice(None), *joint)]
        self.round += 1
        over = self.round >= self.rounds
        agents = self.agents
        if over:
            self.agents = []
        return (
            {a: np.int64(0) for a in agents},
            {a: float(paid[i]) for i, a in enumerate(agents)},
            dict.fromkeys(agents, False),
            dict.fromkeys(agents, over),
            {a: {} for a in agents},
        )

    def render(self) -> None:
        """Nothing to draw."""

    def close(self) -> None:
        """Nothing to release."""
