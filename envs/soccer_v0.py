"""Littman's (1994) soccer: two players, one ball, a 4 × 5 field, moves in random order.

Source: M. L. Littman, "Markov games as a framework for multi-agent reinforcement learning",
ICML 1994, §6 and Figure 2 (the game is the classic test of minimax-Q; the MARL tutorial, seed
``003``, names minimax-Q but gives no game).

The dynamics are written once (:func:`move` and :func:`outcomes`) and serve both the env's
``step`` and the exact model (:func:`model`) that planners solve.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from pettingzoo import ParallelEnv
from scipy import sparse

from envs import _render
from envs._parallel import ParallelStep, discrete_joint_action

__all__ = [
    "ACTIONS",
    "AGENTS",
    "COLS",
    "GOAL_ROWS",
    "N_STATES",
    "ROWS",
    "SoccerEnv",
    "decode",
    "encode",
    "hand_built_policy",
    "model",
    "move",
    "outcomes",
    "parallel_env",
    "start_states",
]

ROWS, COLS = 4, 5
#: the rows of the field whose edge cells open into a goal (the middle two: Littman's Figure 2).
GOAL_ROWS = (1, 2)
#: the players; A scores through the left edge, B through the right.
AGENTS = ("A", "B")
#: the actions' names, in the order of the action indices.
ACTIONS = ("N", "S", "E", "W", "stand")
_DELTA = ((-1, 0), (1, 0), (0, 1), (0, -1), (0, 0))  # (row, column) a move
#: the column a player's scoring move leads to (off the field).
_GOAL_COLUMN = (-1, COLS)
#: the starting cells of A and B (row, column): Littman's Figure 2, A right of the centre.
START = ((1, 3), (2, 1))

# the states: (A's cell, B's cell, who has the ball) with distinct cells, cell = row·COLS + column
_CELLS = ROWS * COLS
STATES = np.array(
    [(a, b, ball) for a in range(_CELLS) for b in range(_CELLS) if a != b for ball in (0, 1)],
    dtype=np.intp,
)
N_STATES = len(STATES)  #: 760 = 20 · 19 · 2
_INDEX = np.full((_CELLS, _CELLS, 2), -1, dtype=np.intp)
_INDEX[STATES[:, 0], STATES[:, 1], STATES[:, 2]] = np.arange(N_STATES)

Cells = tuple[tuple[int, int], tuple[int, int]]


def encode(cells: Cells, ball: int) -> int:
    """The state index of A's and B's ``(row, column)`` cells and the ball's holder (0 A, 1 B)."""
    (ra, ca), (rb, cb) = cells
    return int(_INDEX[ra * COLS + ca, rb * COLS + cb, ball])


def decode(state: int) -> tuple[Cells, int]:
    """The inverse of :func:`encode`: ``((A's cell, B's cell), ball)``."""
    a, b, ball = STATES[int(state)]
    return ((int(a) // COLS, int(a) % COLS), (int(b) // COLS, int(b) % COLS)), int(ball)


def start_states() -> tuple[int, int]:
    """The two starting states: the ball with A, the ball with B (drawn with equal chance)."""
    return encode(START, 0), encode(START, 1)


def move(cells: list[tuple[int, int]], ball: int, player: int, action: int) -> tuple[int, bool]:
    """One player's move (``cells`` updated in place); the new holder of the ball and whether
    the player scored.

    Littman's rules: a move onto the other player's cell does not take place and the ball goes
    to the player who stood still; the holder of the ball who steps into its goal (A: off the
    left edge, B: off the right, in :data:`GOAL_ROWS`) scores. Any other move off the field
    does not take place (ours: Littman does not say; no own goals).
    """
    dr, dc = _DELTA[action]
    if dr == dc == 0:
        return ball, False
    r, c = cells[player][0] + dr, cells[player][1] + dc
    other = 1 - player
    if (r, c) == cells[other]:
        return other, False
    if ball == player and c == _GOAL_COLUMN[player] and r in GOAL_ROWS:
        return ball, True
    if 0 <= r < ROWS and 0 <= c < COLS:
        cells[player] = (r, c)
    return ball, False


def outcomes(state: int, action_a: int, action_b: int, a_first: bool) -> tuple[int, int]:
    """The result of both players' actions in ``state`` when A moves first (``a_first``) or B
    does: ``(next state, scorer)`` — the scorer 0 (A), 1 (B) or −1 (nobody; the game goes on;
    after a goal the next state is the positions as they were when the goal was scored)."""
    (ca, cb), ball = decode(state)
    cells = [ca, cb]
    actions = (action_a, action_b)
    for player in (0, 1) if a_first else (1, 0):
        ball, scored = move(cells, ball, player, actions[player])
        if scored:
            return encode((cells[0], cells[1]), ball), player
    return encode((cells[0], cells[1]), ball), -1


def model() -> tuple[sparse.csr_array, npt.NDArray[np.float64]]:
    """The exact model of the game for planners: ``P`` and ``R``.

    ``P`` is a sparse ``[(S + 1) · 25, S + 1]`` matrix, row ``(s · 5 + a) · 5 + b`` the
    distribution of the next state after A's action a and B's action b in state s (each move
    order has probability ½); state ``S`` (= :data:`N_STATES`) is the end of the game,
    absorbing, entered by a goal. ``R[i, s, a, b]`` is player i's expected reward (A's is +1 for
    A's goal, −1 for B's; B's is its negative).
    """
    n = N_STATES + 1
    rows, cols, probs = [], [], []
    R = np.zeros((2, n, 5, 5))
    for s in range(N_STATES):
        for a in range(5):
            for b in range(5):
                row = (s * 5 + a) * 5 + b
                for a_first in (True, False):
                    s2, scorer = outcomes(s, a, b, a_first)
                    rows.append(row)
                    cols.append(N_STATES if scorer >= 0 else s2)
                    probs.append(0.5)
                    if scorer >= 0:
                        R[0, s, a, b] += 0.5 * (1.0 if scorer == 0 else -1.0)
    end = np.arange(N_STATES * 25, n * 25)
    rows.extend(end.tolist())
    cols.extend([N_STATES] * 25)
    probs.extend([1.0] * 25)
    R[1] = -R[0]
    P = sparse.csr_array((probs, (rows, cols)), shape=(n * 25, n))
    P.sum_duplicates()
    return P, R


def parallel_env(**kwargs: Any) -> SoccerEnv:
    """Create a :class:`SoccerEnv` (PettingZoo ``ParallelEnv``); see it for arguments."""
    return SoccerEnv(**kwargs)


class SoccerEnv(ParallelEnv[str, np.int64, np.int64]):
    """Littman's soccer as a PettingZoo parallel env.

    ## Description

    A 4 × 5 field; players A and B on distinct cells, one of them holding the ball. Every step
    both choose a move at once and the two moves are executed in random order (each order with
    probability ½). A move onto the other player's cell does not take place and gives the ball
    to the player who stood still ("a good defensive manoeuvre is to stand where the other
    player wants to go"). The holder of the ball scores by stepping off the field into its goal:
    A through the left edge, B through the right, in the middle two rows.

    ## Action Space

    ``Discrete(5)`` for each player: N, S, E, W, stand (:data:`ACTIONS`).

    ## Observation Space

    ``Discrete(760)``: the state (both players' cells and who holds the ball, :func:`encode` /
    :func:`decode`), the same for both players (the game is fully observed).

    ## Rewards

    A goal pays the scorer +1 and the other −1 (zero-sum); every other step pays 0.

    ## Starting State

    A at row 1, column 3 and B at row 2, column 1 (rows from the top, columns from the left:
    Littman's Figure 2); the ball to A or B with probability ½ each.

    ## Episode End

    Terminated by a goal (one game; Littman's board is reset for the next game, which here is
    the next episode). Truncated — a draw — after ``max_steps`` steps (ours: the issue's step
    limit), and, with ``draw_probability`` p > 0, at every step with probability p (Littman's
    game: "a 10% chance of step termination", p = 0.1; drawn from the env's generator after
    the move order, so that p = 0 leaves every seeded game as it was).

    ## Arguments

    | Argument | Default | Description |
    |---|---|---|
    | ``max_steps`` | 100 | steps after which the game is a draw (ours) |
    | ``draw_probability`` | 0.0 | a step's chance of ending the game in a draw (Littman: 0.1) |
    | ``render_mode`` | None | ``"rgb_array"`` for frames |
    """

    metadata = {"render_modes": ["rgb_array"], "name": "soccer_v0", "is_parallelizable": True}
    #: pixels a cell side in the frames.
    CELL = 48

    def __init__(
        self, max_steps: int = 100, draw_probability: float = 0.0, render_mode: str | None = None
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unsupported render_mode {render_mode!r}")
        if int(max_steps) < 1:
            raise ValueError(f"max_steps must be ≥ 1, got {max_steps}")
        if not 0.0 <= float(draw_probability) < 1.0:
            raise ValueError(f"draw_probability must be in [0, 1), got {draw_probability}")
        self.max_steps = int(max_steps)
        self.draw_probability = float(draw_probability)
        self.render_mode = render_mode
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self.observation_spaces = {a: spaces.Discrete(N_STATES) for a in AGENTS}
        self.action_spaces = {a: spaces.Discrete(len(ACTIONS)) for a in AGENTS}
        self.rng = np.random.default_rng()
        self.state_index = start_states()[0]
        self.steps = 0

    def observation_space(self, agent: str) -> spaces.Discrete:
        """``Discrete(760)``: the state, shared by both players."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        """``Discrete(5)``: N, S, E, W, stand."""
        return self.action_spaces[agent]

    def _observations(self) -> dict[str, np.int64]:
        return {a: np.int64(self.state_index) for a in AGENTS}

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.int64], dict[str, dict[str, Any]]]:
        """Start a game; ``seed`` re-creates the generator (the ball's first holder, the move
        orders), otherwise it continues."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.agents = list(self.possible_agents)
        self.steps = 0
        self.state_index = start_states()[int(self.rng.integers(2))]
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]) -> ParallelStep[np.int64]:
        """Both players' moves, in random order."""
        joint = discrete_joint_action(self, actions)
        a_first = bool(self.rng.integers(2) == 0)
        self.state_index, scorer = outcomes(self.state_index, joint[0], joint[1], a_first)
        self.steps += 1
        over = scorer >= 0
        truncated = not over and (
            self.steps >= self.max_steps
            or (self.draw_probability > 0.0 and self.rng.random() < self.draw_probability)
        )
        reward = 0.0 if not over else (1.0 if scorer == 0 else -1.0)
        agents = self.agents
        if over or truncated:
            self.agents = []
        return (
            self._observations(),
            {"A": reward, "B": -reward},
            dict.fromkeys(agents, over),
            dict.fromkeys(agents, truncated),
            {a: {} for a in agents},
        )

    def render(self) -> npt.NDArray[np.uint8] | None:
        """An ``rgb_array`` frame: the field, the goals, A (red), B (blue), the ball (white, on
        its holder); None without ``render_mode``."""
        if self.render_mode is None:
            return None
        cell, margin = self.CELL, self.CELL // 2
        canvas = _render.blank(COLS * cell + 2 * margin, ROWS * cell, (40, 140, 60))
        for r in range(ROWS):
            for c in range(COLS):
                if (r + c) % 2:
                    x0, y0 = margin + c * cell, r * cell
                    _render.fill_rect(canvas, x0, y0, x0 + cell, y0 + cell, (50, 155, 70))
        for x0 in (0, margin + COLS * cell):
            y0, y1 = GOAL_ROWS[0] * cell, (GOAL_ROWS[-1] + 1) * cell
            _render.fill_rect(canvas, x0, y0, x0 + margin, y1, (230, 230, 230))
        (ca, cb), ball = decode(self.state_index)
        for (r, c), colour in ((ca, (200, 40, 40)), (cb, (40, 70, 200))):
            cx, cy = margin + (c + 0.5) * cell, (r + 0.5) * cell
            _render.fill_circle(canvas, cx, cy, 0.38 * cell, colour)
        r, c = (ca, cb)[ball]
        cx, cy = margin + (c + 0.5) * cell, (r + 0.5) * cell
        _render.fill_circle(canvas, cx, cy, 0.16 * cell, (255, 255, 255))
        return canvas

    def close(self) -> None:
        """Nothing to release."""


def hand_built_policy(agent: str) -> Any:
    """A hand-built player (ours; Littman's "simple rules for scoring and blocking" are not
    given): a policy ``(obs, rng) -> action`` in the convention of :mod:`envs.baselines`.

    With the ball: into a goal row, then straight at the goal, sidestepping (to the other goal
    row) when the opponent stands in the way. Without it: to the cell just in front of the
    opponent on its way to its goal, and stand there.
    """
    me = AGENTS.index(agent)
    toward = -1 if me == 0 else 1  # the column step to my goal
    north, south, east, west, stand = range(5)
    horizontal = west if toward < 0 else east

    def step_to(src: tuple[int, int], dst: tuple[int, int], avoid: tuple[int, int]) -> int:
        for dr, dc, action in (
            (np.sign(dst[0] - src[0]), 0, north if dst[0] < src[0] else south),
            (0, np.sign(dst[1] - src[1]), west if dst[1] < src[1] else east),
        ):
            if (dr or dc) and (src[0] + dr, src[1] + dc) != avoid:
                return action
        return stand

    def policy(obs: Any, _rng: np.random.Generator) -> int:
        cells, ball = decode(int(obs))
        mine, theirs = cells[me], cells[1 - me]
        if ball == me:
            if mine[0] not in GOAL_ROWS:
                row = min(GOAL_ROWS, key=lambda g: abs(g - mine[0]))
                if (row, mine[1]) != theirs:
                    return north if row < mine[0] else south
            if (mine[0], mine[1] + toward) != theirs:
                return horizontal
            other_row = GOAL_ROWS[1] if mine[0] == GOAL_ROWS[0] else GOAL_ROWS[0]
            return step_to(mine, (other_row, mine[1]), theirs)
        # block: the cell in front of the opponent, towards the goal it attacks (mine is theirs)
        front = (theirs[0], int(np.clip(theirs[1] - toward, 0, COLS - 1)))
        if front == mine:
            return stand
        return step_to(mine, front, theirs)

    return policy
