"""Multi-robot hose transport on a grid: a PettingZoo parallel env and a central Gymnasium view.

Source: the MARL-for-control lecture (seed ``000``; Fernandez-Gauna et al., Information Sciences
317 (2015) and 232 (2013), Robotics and Autonomous Systems 61 (2013), PLoS ONE 10(7) (2015)).
The lecture gives the grid (5×4), the robots (2; 3 and 4 for transfer and scaling), four moves
a robot, the state (the robots' cells), the goal reward +1, the four constraint breaks (hose
overstretched, driven over, collision, leaving the grid) as undesired terminal states with
negative rewards ``R_i^U``, and the simplified hose model: line segments between consecutive
robots. Everything else is ours, marked [ours] below and in :class:`HoseModel`, chosen once.

One dynamics, :class:`HoseModel` (plain, deterministic given a generator), serves two views:

* :class:`HoseTransportParallelEnv` (``parallel_env(...)``): one PettingZoo agent a robot,
  ``robot_0 … robot_{n−1}``, each with its own four moves and the shared state;
* :class:`HoseTransportEnv` (``fuzzyrl/HoseTransport-v0``): one central agent choosing the
  joint action (the lecture's "single-agent approach": 4ⁿ joint actions).

And two models of the hose (the transfer experiment's source and target):

* ``slack=False`` — the lecture's partially constrained model (PCM): the hose of segment j is
  the straight line between robots j and j+1;
* ``slack=True`` — a richer target model [ours]: each segment's hose also has an intermediate
  point. A segment shorter than the hose is slack and its hose bulges to one side of the line
  (``Y_j ∈ {taut, left, right}`` of the direction robot j → robot j+1, a part of the state the
  source model lacks); the hose then lies somewhere in the triangle of robot j, the bulge
  point and robot j+1, the bulge point at height ``√((L/2)² − (d/2)²)`` beside the segment's
  midpoint (a hose of length L hanging as a triangle over a gap d). The hose is dragged: a
  segment whose robots move across it (their summed moves have a component along its normal)
  trails its hose behind, on the other side; a segment pulled along its length (or not
  moved) lets its loop fall to either side with probability ½; a segment at full length is
  taut. Driving onto the bulged hose is a break the source model does not know (except on the
  move that completes the task, which ends it first) — the robots' motion is the same in both
  models, so the source is a PCM of the target (conditions P1–P4,
  :func:`fuzzyrl.agents.pcm_transfer.check_pcm`).

## Description

Robots on a ``width`` × ``height`` grid of cells (x = 0 … width−1 to the right, y = 0 …
height−1 upwards), linked in a chain by a hose: segment j joins robot j to robot j+1. Every
step, every robot moves one cell (``turns=False``, all at once) or only the robot whose turn it
is (``turns=True``: robot ``t mod n`` at step t, the round-robin schedule of D-RR-QL; the other
robots' actions are ignored). Then the four constraints are checked on the move from the cells
``p`` to the cells ``p'``; a break fires its ``R_i^U = −1``:

* ``overstretch`` — consecutive robots end farther apart than ``hose_length`` (Euclidean
  distance of the cell centres);
* ``drive_over`` — a robot that moves ends within ``robot_radius`` of the hose as it lay
  before the move, but within ``robot_radius`` of neither robot of that segment (those are
  the hose's ends) [ours: driving onto the hose, judged on the hose before the move];
* ``collision`` — two robots end in the same cell or swap cells [ours: swapping is passing
  through each other];
* ``outside`` — a robot ends outside the grid.

## Action Space

``Discrete(4)`` a robot: 0 up (y+1), 1 down (y−1), 2 left (x−1), 3 right (x+1). The central
view: ``Discrete(4ⁿ)``, the joint action ``(u_0, …, u_{n−1})`` in C order (robot 0 varies
slowest: index ``Σ_i u_i 4^{n−1−i}``), the order of :mod:`fuzzyrl.agents.stochastic_game`.

## Observation Space

``Discrete(n_states)``: the state index ``np.ravel_multi_index(variables + offsets, state_dims)``
of the state variables ``(x_0, y_0, dx_1, dy_1, …, dx_{n−1}, dy_{n−1})``: robot 0's cell and
each robot's offset from the one before it, ``(dx_i, dy_i) = p_i − p_{i−1}``, which the hose
keeps within ``±K``, ``K = ⌊hose_length⌋`` (offset by K to index from 0). ``state_dims =
(width, height) + (2K+1, 2K+1) × (n−1)``: 5·4·5·5 = 500 indices with 2 robots, of which 222
are states the robots can be in (:meth:`HoseModel.valid_states`). [ours: the lecture's state is
the robots' cells, ⟨(2, 2), (4, 4)⟩; this is the same state (a one-to-one recoding of the
cells), written so that the constraints that depend only on where the robots are relative to
each other — overstretch, collision, driving over the hose — are functions of a subset of the
variables, the modules of MSAV (:meth:`HoseModel.module_variables`).] With ``slack=True`` the
variables ``Y_0 … Y_{n−2}`` (0 taut, 1 left, 2 right) follow, ``state_dims`` gaining a 3 for
each, so the source state of a target state is ``target_state // 3^{n−1}``. Every robot
observes the whole state. :meth:`HoseModel.decode` gives the cells of a state.

## Rewards

The lecture's reward: +1 when the hose's end reaches the goal cell without a break, −1 when
a constraint breaks, 0 otherwise. Its modular parts are in ``info``: ``info["R_G"]`` (the goal
reward ``R^G``, +1 or 0) and ``info["R_U"] = {constraint: R_i^U}`` (all four, −1 for each
that broke, 0 for the others); several constraints may break in one move, so the reward is
``R^G + min(0, Σ_i R_i^U)`` [ours: the lecture's ``R = R^G + Σ_i R_i^U`` is the same where at
most one breaks at a time]. The central view's ``info["failure"]`` is True on a break (a
failure, not a success, in the loop's records). In the parallel env every robot gets the same
reward and info (a cooperative game).

## Starting State

Robot i at ``(0, i)`` (the robots in a column at the left edge) [ours]; with ``slack=True``
every segment (slack: length 1 < ``hose_length``) bulges to its left, −x: the hose trails
behind the chain, away from the goal [ours]. Nothing is random in the start state.

## Episode End

Terminated at the goal — the last robot, the hose's end, in the goal cell ``(width−1,
height−1)``, the far corner [ours: the lecture gives no goal; carrying the hose's end across
the area, 6 steps from the start with 2 robots, every robot moving every step] — or at a
break; on a break the move is not carried out (the robots are stopped where they stood: the
observation is the state before the move) [ours]. Truncated after ``max_steps`` steps [ours].

## Arguments

| Argument | Default | Description |
|---|---|---|
| ``n_robots`` | 2 | robots in the chain (2 … height) |
| ``width``, ``height`` | 5, 4 | the grid (the lecture's) |
| ``hose_length`` | 2.5 | the length of a segment's hose, the overstretch limit [ours, below] |
| ``robot_radius`` | 0.5 | how near the hose a robot drives over it [ours: half a cell] |
| ``slack`` | False | the richer target model (above; with simultaneous moves only) |
| ``turns`` | False | one robot moves a step, in turn (round-robin) |
| ``max_steps`` | 50 | steps before truncation [ours] |

Why a hose of 2.5 cells [ours]: with four moves and no "stay", moving all robots at once keeps
the parity of every offset ``dx_i + dy_i``; the robots start adjacent (odd), so with a hose of
2 they could only ever be adjacent and never lie far enough apart to drive over the hose. With
2.5 a robot can also be a knight's move from the one before it (√5 ≈ 2.24), where the straight
hose passes within 1/√5 ≈ 0.45 of two cells beside it, so every constraint can break.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import product
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from pettingzoo import ParallelEnv

from envs._parallel import ParallelStep

IntArray = npt.NDArray[np.int64]

__all__ = [
    "CONSTRAINTS",
    "MOVES",
    "HoseModel",
    "HoseTransportEnv",
    "HoseTransportParallelEnv",
    "parallel_env",
]

#: the constraints, in the order of the modules of a modular learner.
CONSTRAINTS = ("overstretch", "drive_over", "collision", "outside")
#: cell offsets (dx, dy) of the actions up, down, left, right.
MOVES = np.array([[0, 1], [0, -1], [-1, 0], [1, 0]], dtype=np.int64)
#: the values of a segment's hose variable Y_j.
TAUT, LEFT, RIGHT = 0, 1, 2


Point = tuple[float, float]


def _distance_to_segment(p: Point, a: Point, b: Point) -> float:
    """Euclidean distance from ``p`` to the segment ``a b`` (plain floats: a few 2-d points)."""
    abx, aby = b[0] - a[0], b[1] - a[1]
    norm2 = abx * abx + aby * aby
    t = (
        0.0
        if norm2 == 0
        else min(1.0, max(0.0, ((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / norm2))
    )
    return math.hypot(p[0] - a[0] - t * abx, p[1] - a[1] - t * aby)


@dataclass(frozen=True)
class HoseModel:
    """The dynamics of the hose-transport task (module docstring): plain data and functions.

    A state is ``(cells, hose)``: ``cells[n, 2]`` the robots' cells, ``hose[n−1]`` the
    segments' Y_j (all TAUT in the source model, ``slack=False``).
    """

    n_robots: int = 2
    width: int = 5
    height: int = 4
    hose_length: float = 2.5
    robot_radius: float = 0.5
    slack: bool = False
    _cell_dims: tuple[int, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not 2 <= self.n_robots <= self.height:
            raise ValueError(f"n_robots must be 2 … height ({self.height}), got {self.n_robots}")
        if self.width < 2:
            raise ValueError(f"width must be ≥ 2, got {self.width}")
        if not 1.0 <= self.hose_length:
            raise ValueError(f"hose_length must be ≥ 1 (one cell), got {self.hose_length}")
        k = 2 * int(np.floor(self.hose_length + 1e-9)) + 1
        dims = (self.width, self.height) + (k, k) * (self.n_robots - 1)
        object.__setattr__(self, "_cell_dims", dims)

    # -- states ----------------------------------------------------------------------------------
    @property
    def reach(self) -> int:
        """K: how far (in cells, on each axis) a robot can be from the one before it."""
        return int(np.floor(self.hose_length + 1e-9))

    @property
    def state_dims(self) -> tuple[int, ...]:
        """The sizes of the state variables ``(x_0, y_0, dx_1, dy_1, …, [Y_0, …])``."""
        return self._cell_dims + ((3,) * (self.n_robots - 1) if self.slack else ())

    def module_variables(self) -> dict[str, tuple[int, ...]]:
        """The state variables each constraint depends on (with the joint action): the robots'
        offsets (and the hose's Y) for overstretch, collision and driving over the hose; every
        variable for leaving the grid. Each constraint's break is a function of these
        variables and the joint action (by construction of :meth:`breaks`)."""
        n_cells = len(self._cell_dims)
        relative = tuple(range(2, n_cells))
        hose = tuple(range(n_cells, len(self.state_dims)))
        return {
            "overstretch": relative,
            "drive_over": relative + hose,
            "collision": relative,
            "outside": tuple(range(len(self.state_dims))),
        }

    @property
    def n_states(self) -> int:
        return int(np.prod(self.state_dims))

    def encode(self, cells: IntArray, hose: IntArray) -> int:
        """The state index of cells (inside the grid, each within K of the one before) and hose
        variables."""
        return int(np.ravel_multi_index(self.variables(cells, hose), self.state_dims))

    def decode(self, state: int) -> tuple[IntArray, IntArray]:
        """``(cells[n, 2], hose[n−1])`` of a state index."""
        v = np.array(np.unravel_index(int(state), self.state_dims), dtype=np.int64)
        steps = v[2 : 2 * self.n_robots].reshape(self.n_robots - 1, 2) - self.reach
        cells = np.cumsum(np.vstack([v[:2], steps]), axis=0)
        hose = v[2 * self.n_robots :] if self.slack else np.zeros(self.n_robots - 1, np.int64)
        return cells, hose

    def variables(self, cells: IntArray, hose: IntArray) -> tuple[int, ...]:
        """The state variables of cells and hose, unbounded (cells may lie outside the grid, as
        the physical outcome of a breaking move does): what :meth:`encode` ravels."""
        offsets = np.diff(cells, axis=0) + self.reach
        return (*map(int, cells[0]), *map(int, np.ravel(offsets))) + (
            tuple(map(int, hose)) if self.slack else ()
        )

    def outcomes(self, state: int, action: int) -> list[tuple[tuple[int, ...], float, float]]:
        """The outcomes of the joint action of index ``action`` (C order) from state
        ``state``: ``(next state variables, probability, reward)`` — the finite model that
        :func:`fuzzyrl.agents.pcm_transfer.check_pcm` compares."""
        cells, hose = self.decode(state)
        joint = np.array(np.unravel_index(int(action), (len(MOVES),) * self.n_robots))
        return [
            (self.variables(new, h), p, r_g - float(r_u.any()))
            for new, h, p, r_u, r_g in self.transitions(cells, hose, joint)
        ]

    def is_valid(self, cells: IntArray, hose: IntArray) -> bool:
        """Whether the robots can be in these cells: inside the grid, in distinct cells, no
        segment longer than the hose (and a taut hose exactly where a segment is at full
        length, in the slack model)."""
        inside = ((cells >= 0) & (cells < np.array([self.width, self.height]))).all()
        distinct = len({tuple(c) for c in cells}) == self.n_robots
        gap = np.linalg.norm(np.diff(cells, axis=0), axis=1)
        if not (inside and distinct and (gap <= self.hose_length + 1e-9).all()):
            return False
        if self.slack:
            taut = gap >= self.hose_length - 1e-9
            return bool(((hose == TAUT) == taut).all())
        return True

    def valid_states(self) -> list[int]:
        """The indices of the states the robots can be in (:meth:`is_valid`), in order."""
        out = []
        for s in range(self.n_states):
            cells, hose = self.decode(s)
            if self.is_valid(cells, hose):
                out.append(s)
        return out

    def start_cells(self) -> IntArray:
        return np.array([[0, i] for i in range(self.n_robots)], dtype=np.int64)

    def goal_cell(self) -> IntArray:
        """The cell the hose's end (the last robot) is to reach: the far corner."""
        return np.array([self.width - 1, self.height - 1], dtype=np.int64)

    # -- the hose ----------------------------------------------------------------------------------
    def bulge_point(self, a: Any, b: Any, side: int) -> Point | None:
        """The intermediate hose point of a slack segment from ``a`` to ``b`` (None if taut)."""
        dx, dy = float(b[0] - a[0]), float(b[1] - a[1])
        d = math.hypot(dx, dy)
        if side == TAUT or d >= self.hose_length:
            return None
        height = math.sqrt(max((self.hose_length / 2) ** 2 - (d / 2) ** 2, 0.0))
        h = height / d if side == LEFT else -height / d  # along the left normal (−dy, dx) / d
        return ((a[0] + b[0]) / 2.0 - h * dy, (a[1] + b[1]) / 2.0 + h * dx)

    def hose_pieces(
        self, cells: Any, hose: Any, j: int, loops: bool = True
    ) -> list[tuple[Point, Point]]:
        """The straight pieces where segment j's hose may lie, each ``(start, end)`` point: the
        line from robot j to robot j+1, and, for a bulging hose, the two lines through its
        bulge point (the hose lies somewhere in that triangle, so a robot on any of its sides
        drives over it; the slack model's breaks include the line model's). ``loops=False``:
        the line only."""
        a = (float(cells[j][0]), float(cells[j][1]))
        b = (float(cells[j + 1][0]), float(cells[j + 1][1]))
        mid = self.bulge_point(a, b, int(hose[j])) if self.slack and loops else None
        return [(a, b)] if mid is None else [(a, b), (a, mid), (mid, b)]

    # -- dynamics ----------------------------------------------------------------------------------
    def breaks(
        self, cells: IntArray, hose: IntArray, new: IntArray, movers: IntArray, loops: bool = True
    ) -> IntArray:
        """Which constraints (:data:`CONSTRAINTS` order, 0/1) the move ``cells → new`` breaks
        (``loops=False``: the slack hose's loops are not driven over)."""
        n = self.n_robots
        old_c = [(int(x), int(y)) for x, y in cells]
        new_c = [(int(x), int(y)) for x, y in new]
        overstretch = any(
            math.dist(new_c[j], new_c[j + 1]) > self.hose_length + 1e-9 for j in range(n - 1)
        )
        outside = any(not (0 <= x < self.width and 0 <= y < self.height) for x, y in new_c)
        collision = any(
            new_c[i] == new_c[k] or (new_c[i] == old_c[k] and new_c[k] == old_c[i])
            for i in range(n)
            for k in range(i + 1, n)
        )
        r = self.robot_radius
        drive_over = False
        for i in np.flatnonzero(movers):
            p = (float(new_c[i][0]), float(new_c[i][1]))
            for j in range(n - 1):
                if min(math.dist(p, old_c[j]), math.dist(p, old_c[j + 1])) < r:
                    continue  # at the hose's ends: on a robot's cell, not on the hose
                for a, b in self.hose_pieces(old_c, hose, j, loops):
                    drive_over = drive_over or _distance_to_segment(p, a, b) < r
        return np.array([overstretch, drive_over, collision, outside], dtype=np.int64)

    def hose_outcomes(
        self, cells: IntArray, new: IntArray, hose: IntArray
    ) -> list[tuple[IntArray, float]]:
        """The hose's next variables after the robots move from ``cells`` to ``new``, with
        their probabilities (the slack model's dragged hose, module docstring)."""
        if not self.slack:
            return [(hose.copy(), 1.0)]
        choices = []
        for j in range(self.n_robots - 1):
            direction = new[j + 1] - new[j]
            d = float(np.linalg.norm(direction))
            normal = np.array([-direction[1], direction[0]])  # to the left of j → j+1
            across = float(np.dot((new[j] - cells[j]) + (new[j + 1] - cells[j + 1]), normal))
            if d >= self.hose_length - 1e-9:
                choices.append([(TAUT, 1.0)])
            elif across > 0:  # the segment moves to its left: the hose trails on its right
                choices.append([(RIGHT, 1.0)])
            elif across < 0:
                choices.append([(LEFT, 1.0)])
            else:  # pulled along its length (or not moved): the loop falls either way
                choices.append([(LEFT, 0.5), (RIGHT, 0.5)])
        return [
            (np.array([v for v, _ in combo], dtype=np.int64), float(np.prod([p for _, p in combo])))
            for combo in product(*choices)
        ]

    def movers(self, turn: int | None) -> IntArray:
        """0/1 a robot: who moves this step (everyone, or the robot whose turn it is)."""
        m = np.ones(self.n_robots, dtype=np.int64)
        if turn is not None:
            m[:] = 0
            m[turn % self.n_robots] = 1
        return m

    def transitions(
        self, cells: IntArray, hose: IntArray, actions: IntArray, turn: int | None = None
    ) -> list[tuple[IntArray, IntArray, float, IntArray, float]]:
        """Every outcome of the joint action from ``(cells, hose)``: ``(new cells, new hose,
        probability, R_U (CONSTRAINTS order), R_G)``. The new cells are the robots' cells
        after the move whether or not it breaks a constraint (they may lie outside the grid):
        the physical outcome, which the envs stop on a break. The move that brings the hose's
        end to the goal completes the task: the slack model's loops are not checked on it
        [ours: so that the target keeps every goal of the source, P3]."""
        movers = self.movers(turn)
        new = cells + MOVES[np.asarray(actions, dtype=np.int64)] * movers[:, None]
        goal = bool((new[-1] == self.goal_cell()).all())
        broken = self.breaks(cells, hose, new, movers, loops=not goal)
        r_u = np.where(broken > 0, -1.0, 0.0)
        r_g = float(goal and not broken.any())
        if broken[CONSTRAINTS.index("outside")]:
            return [(new, hose.copy(), 1.0, r_u, r_g)]
        return [(new, h, p, r_u, r_g) for h, p in self.hose_outcomes(cells, new, hose)]

    def reset(self, rng: np.random.Generator) -> tuple[IntArray, IntArray]:
        """The starting cells and hose (module docstring)."""
        cells = self.start_cells()
        hose = np.full(self.n_robots - 1, LEFT if self.slack else TAUT, dtype=np.int64)
        return cells, hose


class _Episode:
    """One episode's state on a :class:`HoseModel` (what both views share). The outcomes of a
    move from a state are computed once and kept (:meth:`HoseModel.transitions` is a function
    of the state, the joint action and the turn)."""

    def __init__(self, model: HoseModel, turns: bool, max_steps: int):
        if int(max_steps) < 1:
            raise ValueError(f"max_steps must be ≥ 1, got {max_steps}")
        if turns and model.slack:
            raise ValueError(
                "turns=True with slack=True: the slack (target) model is for simultaneous moves"
            )
        self.model = model
        self.turns = bool(turns)
        self.max_steps = int(max_steps)
        self.t = 0
        self.cells, self.hose = model.start_cells(), np.zeros(model.n_robots - 1, np.int64)
        self.state = model.encode(self.cells, self.hose)
        self._outcomes: dict[tuple[int, tuple[int, ...], int | None], list[Any]] = {}

    def reset(self, rng: np.random.Generator) -> int:
        self.t = 0
        self.cells, self.hose = self.model.reset(rng)
        self.state = self.model.encode(self.cells, self.hose)
        return self.state

    def _resolve(self, actions: IntArray, turn: int | None) -> list[tuple[Any, ...]]:
        """The move's outcomes as the env applies them: ``(probability, cells, hose, state,
        reward, R_U by constraint, R_G, terminated)``, the robots stopped on a break."""
        out = []
        for new, new_hose, p, r_u, r_g in self.model.transitions(
            self.cells, self.hose, actions, turn
        ):
            broken = bool(r_u.any())
            if broken:
                new, new_hose = self.cells, self.hose
            r_u_named = {name: float(v) for name, v in zip(CONSTRAINTS, r_u, strict=True)}
            state = self.model.encode(new, new_hose)
            reward = r_g - float(broken)
            out.append((p, new, new_hose, state, reward, r_u_named, r_g, broken or r_g > 0))
        return out

    def step(
        self, actions: IntArray, rng: np.random.Generator
    ) -> tuple[int, float, bool, bool, dict[str, Any]]:
        turn = self.t % self.model.n_robots if self.turns else None
        key = (self.state, tuple(int(a) for a in actions), turn)
        outcomes = self._outcomes.get(key)
        if outcomes is None:
            outcomes = self._outcomes[key] = self._resolve(actions, turn)
        k = 0 if len(outcomes) == 1 else int(rng.choice(len(outcomes), p=[o[0] for o in outcomes]))
        _, self.cells, self.hose, self.state, reward, r_u, r_g, terminated = outcomes[k]
        self.t += 1
        truncated = not terminated and self.t >= self.max_steps
        info = {"R_U": dict(r_u), "R_G": r_g, "failure": any(r_u.values())}
        return self.state, reward, terminated, truncated, info


def _episode(turns: bool, max_steps: int, render_mode: str | None, model: Any) -> _Episode:
    """The episode state of a view's arguments (the module docstring's)."""
    if render_mode is not None:
        raise ValueError(f"unsupported render_mode {render_mode!r} (the env draws nothing)")
    return _Episode(HoseModel(**model), turns, max_steps)


def parallel_env(**kwargs: Any) -> HoseTransportParallelEnv:
    """Create a :class:`HoseTransportParallelEnv` (PettingZoo ``ParallelEnv``); see the module
    docstring for the arguments."""
    return HoseTransportParallelEnv(**kwargs)


class HoseTransportParallelEnv(ParallelEnv[str, np.int64, np.int64]):
    """Hose transport, one PettingZoo agent a robot (module docstring)."""

    metadata = {"render_modes": [], "name": "hose_transport_v0", "is_parallelizable": True}

    def __init__(
        self,
        turns: bool = False,
        max_steps: int = 50,
        render_mode: str | None = None,
        **model: Any,
    ) -> None:
        self.episode = _episode(turns, max_steps, render_mode, model)
        self.model = self.episode.model
        self.render_mode = render_mode
        self.possible_agents = [f"robot_{i}" for i in range(self.model.n_robots)]
        self.agents: list[str] = []
        self.rng = np.random.default_rng()
        self.observation_spaces = {
            a: spaces.Discrete(self.model.n_states) for a in self.possible_agents
        }
        self.action_spaces = {a: spaces.Discrete(len(MOVES)) for a in self.possible_agents}

    def observation_space(self, agent: str) -> spaces.Discrete:
        """The shared state index."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        """The robot's four moves."""
        return self.action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.int64], dict[str, dict[str, Any]]]:
        """Start an episode; ``seed`` re-creates the generator (the slack hose's draws)."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.agents = list(self.possible_agents)
        s = np.int64(self.episode.reset(self.rng))
        return dict.fromkeys(self.agents, s), {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]) -> ParallelStep[np.int64]:
        """Move the robots (every live robot must be given an action)."""
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"no action for {missing}")
        joint = np.empty(self.model.n_robots, dtype=np.int64)
        for i, agent in enumerate(self.possible_agents):
            if not self.action_spaces[agent].contains(int(actions[agent])):
                raise ValueError(f"{agent}: action {actions[agent]!r} not in Discrete(4)")
            joint[i] = int(actions[agent])
        s, reward, terminated, truncated, info = self.episode.step(joint, self.rng)
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (
            dict.fromkeys(agents, np.int64(s)),
            dict.fromkeys(agents, float(reward)),
            dict.fromkeys(agents, terminated),
            dict.fromkeys(agents, truncated),
            {a: dict(info) for a in agents},
        )

    def render(self) -> None:
        """Nothing to draw."""

    def close(self) -> None:
        """Nothing to release."""


class HoseTransportEnv(gym.Env[np.int64, np.int64]):
    """Hose transport with one central agent choosing the joint action (module docstring)."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        turns: bool = False,
        max_steps: int = 50,
        render_mode: str | None = None,
        **model: Any,
    ) -> None:
        self.episode = _episode(turns, max_steps, render_mode, model)
        self.model = self.episode.model
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(self.model.n_states)
        self.action_space = spaces.Discrete(len(MOVES) ** self.model.n_robots)
        self._joint_dims = (len(MOVES),) * self.model.n_robots

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.int64, dict[str, Any]]:
        super().reset(seed=seed)
        return np.int64(self.episode.reset(self.np_random)), {}

    def step(self, action: Any) -> tuple[np.int64, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} not in {self.action_space}")
        joint = np.array(np.unravel_index(int(action), self._joint_dims), dtype=np.int64)
        s, reward, terminated, truncated, info = self.episode.step(joint, self.np_random)
        return np.int64(s), float(reward), terminated, truncated, info
