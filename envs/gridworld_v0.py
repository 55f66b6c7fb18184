"""The MARL tutorial's 21 × 11 gridworld, for one agent (Gymnasium) and for two (PettingZoo).

Source: the MARL tutorial (seed ``003``), "Markov Decision Process — Example": X = {0, …, 20} ×
{0, …, 10}, U = {N, E, S, W}, x₀ = [10, 7]ᵀ, f([10, 7]ᵀ, E) = [11, 7]ᵀ, ρ(x, S) = −10 and
ρ(x, N) = ρ(x, E) = ρ(x, W) = −1. The tutorial shows the goal only in a figure; the goal cell
is ours (default [20, 0]: 10 moves E and 7 moves S from x₀, so that under discounting the
costly S moves are best made last and the optimal policy is unique off the goal's row and
column), and so are the walls (a move off the grid leaves the agent where it is, at the move's
cost) and the step limit.

The dynamics (:func:`step_cell`, :data:`COST`) are written once; the single-agent env, the
two-agent env and their exact models (:meth:`GridWorldEnv.model`, :meth:`GridWorldTeamEnv.model`,
for planners) all use them.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from pettingzoo import ParallelEnv
from scipy import sparse

from envs import _render
from envs._parallel import ParallelStep, discrete_joint_action

__all__ = [
    "ACTIONS",
    "COST",
    "GridWorldEnv",
    "GridWorldTeamEnv",
    "HEIGHT",
    "N_CELLS",
    "WIDTH",
    "cell_index",
    "parallel_env",
    "step_cell",
]

WIDTH, HEIGHT = 21, 11
N_CELLS = WIDTH * HEIGHT
#: the actions' names in the order of the action indices (the tutorial's U).
ACTIONS = ("N", "E", "S", "W")
_DX, _DY = np.array([0, 1, 0, -1]), np.array([1, 0, -1, 0])  # N, E, S, W: N increases y
#: the reward of each action (the tutorial's ρ).
COST = (-1.0, -1.0, -10.0, -1.0)

Cell = tuple[int, int]


def cell_index(cell: Any) -> Any:
    """The index ``x · 11 + y`` of the cell ``[x, y]`` (ints, or arrays of cells)."""
    if np.ndim(cell[0]) == 0:
        return int(cell[0]) * HEIGHT + int(cell[1])
    return cell[0] * HEIGHT + cell[1]


def index_cell(index: int) -> Cell:
    """The inverse of :func:`cell_index`."""
    return int(index) // HEIGHT, int(index) % HEIGHT


def step_cell(cell: Any, action: Any) -> Any:
    """``f(x, u)``: the cell ``(x, y)`` after ``action`` (the same cell where the move leaves
    the grid); ints, or arrays of many cells and actions at once."""
    dx, dy = _DX[action], _DY[action]
    x = np.clip(cell[0] + dx, 0, WIDTH - 1)  # a unit move off the grid: clipped back in place
    y = np.clip(cell[1] + dy, 0, HEIGHT - 1)
    if np.ndim(x) == 0:
        return int(x), int(y)
    return x, y


def _same(a: Any, b: Any) -> Any:
    """Whether the cells ``a`` and ``b`` (ints or arrays) are the same."""
    return (np.asarray(a[0]) == b[0]) & (np.asarray(a[1]) == b[1])


def _where(mask: Any, a: Any, b: Any) -> Any:
    """The cell ``a`` where ``mask``, else ``b`` (ints or arrays)."""
    x, y = np.where(mask, a[0], b[0]), np.where(mask, a[1], b[1])
    if np.ndim(x) == 0:
        return int(x), int(y)
    return x, y


def _check_cell(name: str, cell: Any) -> Cell:
    x, y = (int(v) for v in cell)
    if not (0 <= x < WIDTH and 0 <= y < HEIGHT):
        raise ValueError(f"{name} {list(cell)} is off the {WIDTH} × {HEIGHT} grid")
    return x, y


class _Frames:
    """The grid drawn as an ``rgb_array``: goals as squares, agents as discs."""

    CELL = 16
    COLOURS = ((200, 40, 40), (40, 70, 200))

    def draw(self, cells: list[Cell], goals: list[Cell]) -> npt.NDArray[np.uint8]:
        s = self.CELL
        canvas = _render.blank(WIDTH * s, HEIGHT * s, (245, 245, 245))
        for k, (gx, gy) in enumerate(goals):
            y0 = (HEIGHT - 1 - gy) * s  # y grows upwards
            light = tuple(int(255 - 0.35 * (255 - v)) for v in self.COLOURS[k])
            _render.fill_rect(canvas, gx * s, y0, (gx + 1) * s, y0 + s, light)  # type: ignore[arg-type]
        for k, (x, y) in enumerate(cells):
            cx, cy = (x + 0.5) * s, (HEIGHT - 1 - y + 0.5) * s
            _render.fill_circle(canvas, cx, cy, 0.4 * s, self.COLOURS[k])
        return canvas


class GridWorldEnv(gym.Env[np.int64, np.int64]):
    """The tutorial's gridworld for one agent (a Gymnasium env, ``fuzzyrl/GridWorld-v0``).

    ## Description

    An agent on the cells ``[x, y]`` of a 21 × 11 grid moves N, E, S or W by one cell a step
    until it reaches the goal.

    ## Action Space

    ``Discrete(4)``: N (y + 1), E (x + 1), S (y − 1), W (x − 1) (:data:`ACTIONS`).

    ## Observation Space

    ``Discrete(231)``: the cell's index ``x · 11 + y`` (:func:`cell_index`).

    ## Rewards

    −10 for a move S, −1 for any other move (also for a move into the wall, which leaves the
    agent in place: ours).

    ## Starting State

    ``start`` (the tutorial's x₀ = [10, 7]); ``start=None``: a cell drawn uniformly among those
    off the goal (exploring starts, ours).

    ## Episode End

    Terminated on reaching the goal; truncated after ``max_steps`` steps.

    ## Arguments

    | Argument | Default | Description |
    |---|---|---|
    | ``start`` | (10, 7) | the starting cell, or None for a uniformly drawn one |
    | ``goal`` | (20, 0) | the goal cell (ours) |
    | ``max_steps`` | 200 | the step limit (ours) |
    | ``render_mode`` | None | ``"rgb_array"`` for frames |
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}

    def __init__(
        self,
        start: Any = (10, 7),
        goal: Any = (20, 0),
        max_steps: int = 200,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unsupported render_mode {render_mode!r}")
        self.goal = _check_cell("goal", goal)
        self.start = None if start is None else _check_cell("start", start)
        if self.start == self.goal:
            raise ValueError("the start is the goal")
        if int(max_steps) < 1:
            raise ValueError(f"max_steps must be ≥ 1, got {max_steps}")
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(N_CELLS)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.cell: Cell = self.start or (0, 0)
        self.steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.int64, dict[str, Any]]:
        super().reset(seed=seed)
        if self.start is None:
            cells = [c for c in range(N_CELLS) if c != cell_index(self.goal)]
            self.cell = index_cell(cells[int(self.np_random.integers(len(cells)))])
        else:
            self.cell = self.start
        self.steps = 0
        return np.int64(cell_index(self.cell)), {}

    def step(self, action: Any) -> tuple[np.int64, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} not in {self.action_space}")
        self.cell = step_cell(self.cell, int(action))
        self.steps += 1
        terminated = self.cell == self.goal
        truncated = not terminated and self.steps >= self.max_steps
        return np.int64(cell_index(self.cell)), COST[int(action)], terminated, truncated, {}

    def render(self) -> npt.NDArray[np.uint8] | None:
        if self.render_mode is None:
            return None
        return _Frames().draw([self.cell], [self.goal])

    def model(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``P[s, a, s']`` and ``R[s, a]`` (:mod:`fuzzyrl.agents.dp`'s form): the goal is
        absorbing with zero reward."""
        P = np.zeros((N_CELLS, 4, N_CELLS))
        R = np.zeros((N_CELLS, 4))
        for s in range(N_CELLS):
            for a in range(4):
                if s == cell_index(self.goal):
                    P[s, a, s] = 1.0
                else:
                    P[s, a, cell_index(step_cell(index_cell(s), a))] = 1.0
                    R[s, a] = COST[a]
        return P, R


def parallel_env(**kwargs: Any) -> GridWorldTeamEnv:
    """Create a :class:`GridWorldTeamEnv` (PettingZoo ``ParallelEnv``); see it for arguments."""
    return GridWorldTeamEnv(**kwargs)


class GridWorldTeamEnv(ParallelEnv[str, np.int64, np.int64]):
    """The tutorial's gridworld with two agents, each with its own goal (a PettingZoo env).

    ## Description

    Two agents move at once on the 21 × 11 grid, each towards its goal. A move onto the cell the
    other agent holds, or onto the cell the other moves to, does not take place (ours: the
    agents never share a cell, and neither passes through the other). An agent on its goal stays
    there (its actions are ignored, and cost nothing) until the other arrives too.

    ## Action Space

    ``Discrete(4)`` for each agent: N, E, S, W.

    ## Observation Space

    ``Discrete(231²)``: the joint state ``cell_0 · 231 + cell_1``, the same for both agents.

    ## Rewards

    Each agent's own move cost (−10 S, −1 otherwise; 0 once on its goal).

    ## Starting State

    ``starts`` (agent 0 at the tutorial's x₀ = [10, 7]; agent 1 ours).

    ## Episode End

    Terminated when both agents are on their goals; truncated after ``max_steps`` steps.

    ## Arguments

    | Argument | Default | Description |
    |---|---|---|
    | ``starts`` | ((10, 7), (10, 3)) | the agents' starting cells |
    | ``goals`` | ((20, 0), (0, 10)) | the agents' goals (ours) |
    | ``max_steps`` | 200 | the step limit (ours) |
    | ``render_mode`` | None | ``"rgb_array"`` for frames |
    """

    metadata = {"render_modes": ["rgb_array"], "name": "gridworld_v0", "is_parallelizable": True}

    def __init__(
        self,
        starts: Any = ((10, 7), (10, 3)),
        goals: Any = ((20, 0), (0, 10)),
        max_steps: int = 200,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unsupported render_mode {render_mode!r}")
        self.starts = [_check_cell(f"start {i}", c) for i, c in enumerate(starts)]
        self.goals = [_check_cell(f"goal {i}", c) for i, c in enumerate(goals)]
        if len(self.starts) != 2 or len(self.goals) != 2:
            raise ValueError("two starts and two goals, one an agent")
        if self.starts[0] == self.starts[1] or self.goals[0] == self.goals[1]:
            raise ValueError("the agents' starts (and goals) must differ")
        if int(max_steps) < 1:
            raise ValueError(f"max_steps must be ≥ 1, got {max_steps}")
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.possible_agents = ["agent_0", "agent_1"]
        self.agents: list[str] = []
        self.observation_spaces = {a: spaces.Discrete(N_CELLS**2) for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(len(ACTIONS)) for a in self.possible_agents}
        self.cells = list(self.starts)
        self.steps = 0

    def observation_space(self, agent: str) -> spaces.Discrete:
        """``Discrete(231²)``: both cells."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        """``Discrete(4)``: N, E, S, W."""
        return self.action_spaces[agent]

    def joint_step(self, cells: Any, actions: Any) -> tuple[Any, Any]:
        """Both agents' moves: ``cells[i]`` is agent i's ``(x, y)`` and ``actions[i]`` its
        action, as ints or as arrays of many states at once (the model's); the new cells, in
        the same form, and each agent's reward."""
        done = [_same(cells[i], self.goals[i]) for i in range(2)]
        moved = [step_cell(cells[i], actions[i]) for i in range(2)]
        targets = [_where(done[i], cells[i], moved[i]) for i in range(2)]
        blocked = [
            _same(targets[i], cells[1 - i]) | _same(targets[i], targets[1 - i]) for i in range(2)
        ]
        new = [_where(blocked[i], cells[i], targets[i]) for i in range(2)]
        cost = np.asarray(COST)
        rewards = [np.where(done[i], 0.0, cost[actions[i]]) for i in range(2)]
        return new, rewards

    def _observations(self) -> dict[str, np.int64]:
        s = cell_index(self.cells[0]) * N_CELLS + cell_index(self.cells[1])
        return {a: np.int64(s) for a in self.possible_agents}

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.int64], dict[str, dict[str, Any]]]:
        """Start from ``starts`` (nothing is random: ``seed`` changes nothing)."""
        self.agents = list(self.possible_agents)
        self.cells = list(self.starts)
        self.steps = 0
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]) -> ParallelStep[np.int64]:
        """Both agents' moves at once."""
        joint = discrete_joint_action(self, actions)
        self.cells, rewards = self.joint_step(self.cells, (joint[0], joint[1]))
        self.steps += 1
        terminated = self.cells == self.goals
        truncated = not terminated and self.steps >= self.max_steps
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (
            self._observations(),
            {a: float(rewards[i]) for i, a in enumerate(agents)},
            dict.fromkeys(agents, terminated),
            dict.fromkeys(agents, truncated),
            {a: {} for a in agents},
        )

    def render(self) -> npt.NDArray[np.uint8] | None:
        """An ``rgb_array`` frame; None without ``render_mode``."""
        if self.render_mode is None:
            return None
        return _Frames().draw(self.cells, self.goals)

    def close(self) -> None:
        """Nothing to release."""

    def model(self) -> tuple[sparse.csr_array, npt.NDArray[np.float64]]:
        """The exact model for planners: ``P`` sparse ``[S · 16, S]`` (row ``s · 16 + 4 u₀ +
        u₁``, S = 231²; deterministic) and ``R[i, s, u₀, u₁]``, agent i's reward. The joint
        state of both goals is absorbing with zero reward (the end); states with both agents on
        one cell never occur and are made absorbing too."""
        S = N_CELLS**2
        s = np.arange(S)
        cells = [
            (s // N_CELLS // HEIGHT, s // N_CELLS % HEIGHT),
            (s % N_CELLS // HEIGHT, s % N_CELLS % HEIGHT),
        ]
        end = (s == cell_index(self.goals[0]) * N_CELLS + cell_index(self.goals[1])) | _same(
            cells[0], cells[1]
        )
        cols = np.empty((S, 4, 4), dtype=np.intp)
        R = np.zeros((2, S, 4, 4))
        for u0 in range(4):
            for u1 in range(4):
                actions = (np.full(S, u0), np.full(S, u1))
                new, rewards = self.joint_step(cells, actions)
                nxt = cell_index(new[0]) * N_CELLS + cell_index(new[1])
                cols[:, u0, u1] = np.where(end, s, nxt)
                R[:, :, u0, u1] = np.where(end, 0.0, rewards)
        P = sparse.csr_array(
            (np.ones(S * 16), (np.arange(S * 16), cols.ravel())), shape=(S * 16, S)
        )
        return P, R
