"""A grid robot that must reach the vicinity of a door while keeping clear of a hazard.

Description
-----------
The task of Berenji's FQ-learning with fuzzy goals and constraints (FUZZ-IEEE 1994; the fuzzy RL
tutorial, seed ``001``): the *system* is crisp — a robot moving on a ``width × height`` grid of
cells — but its *goal* ("the robot must be in the vicinity of door k") and its *constraint*
("keep clear of the hazard") are fuzzy sets, given here as membership functions of distances
(plain numpy; the env knows nothing of fuzzyrl). The doors are in the right-hand wall, the
hazard stands between the start column and the doors, so the shortest way to a door runs
through it.

Memberships (all defaults ours; the paper gives no numbers):

* goal ``μ_G(p) = max(0, 1 − ‖p − door_k‖ / goal_radius)`` ("in the vicinity of door k");
* constraint ``μ_C(x, a) = clip((‖p' − hazard‖ − core_radius) / (clear_radius − core_radius),
  0, 1)`` of the cell ``p'`` the move ``a`` leads to ("keep clear of the hazard"): 0 in the
  hazard's core — the hard part of the constraint — rising to 1 at ``clear_radius``.

The hazard does not change the dynamics or the reward: whether a learner respects the constraint
shows only in ``info``.

Action Space
------------
``Discrete(4)``: 0 north (y + 1), 1 east (x + 1), 2 south (y − 1), 3 west (x − 1). A move into a
wall leaves the robot where it is.

Observation Space
-----------------
``Discrete(width * height)``: the cell index ``y * width + x``.

Rewards
-------
``μ_G`` of the cell reached when that cell is in the goal's vicinity (``μ_G > 0``, which ends
the episode), 0 otherwise; rewards lie in [0, 1], as FQ-learning's confluence with ``μ_C`` wants.

Starting State
--------------
A uniformly random cell of the ``start_columns`` leftmost columns outside the hazard's core.

Episode End
-----------
Terminated on entering the vicinity of door k (``μ_G > 0``); truncated after
``max_episode_steps`` steps.

Info
----
``constraint``: ``μ_C(x, a)`` of every action from the current cell (``[4]``, for the learner's
next choice); ``goal``: ``μ_G`` of the current cell; after a step also ``clearance`` (``μ_C`` of
the move made) and ``violation`` (the move entered the hazard's core: ``μ_C = 0``).

Arguments
---------
``width=11, height=7, doors=((10, 3), (10, 6)), door=0, hazard=(5, 3), core_radius=1.5,
clear_radius=3.0, goal_radius=2.0, start_columns=2, max_episode_steps=100`` (all ours).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

__all__ = ["FuzzyNavigationEnv"]

#: (dx, dy) of the four moves.
MOVES = np.array([[0, 1], [1, 0], [0, -1], [-1, 0]])


class FuzzyNavigationEnv(gym.Env):
    """Reach the vicinity of door ``door`` while keeping clear of the hazard (see the module)."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        width: int = 11,
        height: int = 7,
        doors: tuple[tuple[int, int], ...] = ((10, 3), (10, 6)),
        door: int = 0,
        hazard: tuple[float, float] = (5.0, 3.0),
        core_radius: float = 1.5,
        clear_radius: float = 3.0,
        goal_radius: float = 2.0,
        start_columns: int = 2,
        max_episode_steps: int = 100,
    ) -> None:
        if not 0 <= door < len(doors):
            raise ValueError(f"door {door} not among the {len(doors)} doors")
        if not 0 < core_radius < clear_radius:
            raise ValueError("need 0 < core_radius < clear_radius")
        self.width, self.height = int(width), int(height)
        self.doors = np.asarray(doors, dtype=float)
        self.door = int(door)
        self.hazard = np.asarray(hazard, dtype=float)
        self.core_radius, self.clear_radius = float(core_radius), float(clear_radius)
        self.goal_radius = float(goal_radius)
        self.max_episode_steps = int(max_episode_steps)
        self.observation_space = spaces.Discrete(self.width * self.height)
        self.action_space = spaces.Discrete(len(MOVES))
        xs, ys = np.meshgrid(np.arange(self.width), np.arange(self.height))
        cells = np.stack([xs.ravel(), ys.ravel()], axis=1)  # index y * width + x
        self._cells = cells
        self._goal = self.goal_membership(cells)
        self._clear = self.clearance(cells)
        # the cell each move leads to, [n_cells, 4]
        nxt = cells[:, None, :] + MOVES[None, :, :]
        nxt[..., 0] = np.clip(nxt[..., 0], 0, self.width - 1)
        nxt[..., 1] = np.clip(nxt[..., 1], 0, self.height - 1)
        self._next = nxt[..., 1] * self.width + nxt[..., 0]
        starts = (cells[:, 0] < start_columns) & (self._clear > 0.0) & (self._goal == 0.0)
        self._starts = np.flatnonzero(starts)
        if not len(self._starts):
            raise ValueError("no start cell outside the hazard's core and the goal")
        self._cell = 0
        self._t = 0

    # -- the fuzzy goal and constraint ----------------------------------------------------------
    def goal_membership(self, cells: np.ndarray) -> np.ndarray:
        """μ_G of cells ``[..., 2]``: "in the vicinity of door k"."""
        d = np.linalg.norm(np.asarray(cells, dtype=float) - self.doors[self.door], axis=-1)
        return np.maximum(0.0, 1.0 - d / self.goal_radius)

    def clearance(self, cells: np.ndarray) -> np.ndarray:
        """μ of "clear of the hazard" of cells ``[..., 2]`` (0 in the core, 1 from clear_radius)."""
        d = np.linalg.norm(np.asarray(cells, dtype=float) - self.hazard, axis=-1)
        ramp = (d - self.core_radius) / (self.clear_radius - self.core_radius)
        return np.clip(ramp, 0.0, 1.0)

    def constraint(self, cell: int) -> np.ndarray:
        """``μ_C(x, a)`` of the four moves from cell ``x``."""
        return self._clear[self._next[cell]]

    # -- Gymnasium API ---------------------------------------------------------------------------
    def _info(self) -> dict[str, Any]:
        return {"constraint": self.constraint(self._cell), "goal": float(self._goal[self._cell])}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self._cell = int(self.np_random.choice(self._starts))
        self._t = 0
        return self._cell, self._info()

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}")
        self._cell = int(self._next[self._cell, int(action)])
        self._t += 1
        goal = float(self._goal[self._cell])
        clear = float(self._clear[self._cell])
        terminated = goal > 0.0
        truncated = not terminated and self._t >= self.max_episode_steps
        info = self._info()
        info.update(clearance=clear, violation=clear == 0.0)
        return self._cell, goal, terminated, truncated, info
