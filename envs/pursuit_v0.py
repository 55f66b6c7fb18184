"""Pursuit: a native, vectorised copy of PettingZoo's ``sisl`` pursuit (many games in one numpy
program), and the thesis configuration of the real one.

Sources: J. K. Gupta, M. Egorov & M. Kochenderfer, "Cooperative multi-agent control using deep
reinforcement learning", AAMAS 2017 workshops (the SISL pursuit-evasion domain); PettingZoo's
``pettingzoo.sisl.pursuit_v6`` (1.28), whose rules, observations, rewards and random draws
:class:`PursuitGames` reproduces exactly; D. Salwala, "Evaluation of multi-agent deep
reinforcement learning algorithms in the pursuit-evasion environment", MSc thesis, 2019 (the
configuration of :data:`THESIS_CONFIG`).

## Description

Pursuers and evaders move on an ``x_size`` × ``y_size`` grid with a rectangular obstacle in the
centre; several agents may share a cell. Every step, in PettingZoo's order (its AEC cycle, which
its parallel wrapper runs agent by agent):

1. each pursuer in turn (``pursuer_0`` first) makes its move — a move into the obstacle or off
   the grid leaves it in place — and after each move every pursuer earns
   ``tag_reward · (evaders on its 4 neighbouring cells) / n_pursuers`` (a neighbour off the grid
   is clipped onto the grid, i.e. counts the pursuer's own cell);
2. after the last pursuer's move, the evaders caught are removed: with ``surround=True`` an
   evader is caught when every open neighbouring cell holds a pursuer (4, fewer at the edges
   and beside the obstacle — PettingZoo's count skips a neighbour in row or column 0 when it
   looks for obstacle cells), and every pursuer on such a neighbour earns ``catch_reward``;
   with ``surround=False`` it is caught when ``n_catch`` pursuers stand on its cell, and they
   earn it;
3. every remaining evader moves uniformly at random (one of the 5 actions, drawn in evader
   order from the game's generator), or stays (``freeze_evaders``);
4. every pursuer earns ``urgency_reward``; with ``shared_reward`` every pursuer gets the team's
   mean instead of its own reward.

## Action Space

``Discrete(5)`` a pursuer: 0 x−1, 1 x+1, 2 y+1, 3 y−1, 4 stay.

## Observation Space

``Box(0, max(n_pursuers, n_evaders), (obs_range, obs_range, 3), float32)`` a pursuer: the
``obs_range`` × ``obs_range`` window centred on it, indexed ``[y, x, channel]``; channel 0 is 1
on obstacle cells and off the grid, channel 1 the number of pursuers (itself included),
channel 2 the number of evaders. The window spans ``(obs_range − 1) // 2`` cells to each side,
so with an even ``obs_range`` its last row and column are always "off the grid" (PettingZoo's
behaviour, kept). :meth:`PursuitEnv.state` is the whole grid, ``(y_size, x_size, 3)``.

## Rewards

As above; a pursuer's reward a step is the sum of its ``n_pursuers`` per-move rewards.

## Starting State

From the game's generator, in PettingZoo's order: two uniforms place the spawning window
(``constraint_window``), then the pursuers and then the evaders are placed one at a time by
rejection — a cell off the obstacle and not on or beside (4-neighbourhood) an earlier agent of
the same kind.

## Episode End

Terminated when every evader is caught; truncated after ``max_cycles`` steps (truncation
wins when both happen on the same step, as in PettingZoo).

## Arguments

PettingZoo's, with its defaults: ``x_size=16, y_size=16, max_cycles=500, shared_reward=True,
n_evaders=30, n_pursuers=8, obs_range=7, n_catch=2, freeze_evaders=False, tag_reward=0.01,
catch_reward=5.0, urgency_reward=-0.1, surround=True, constraint_window=1.0,
center_box_size=None`` (the obstacle's ``(width, height)`` in cells; None: PettingZoo's
proportional obstacle), and ``render_mode`` (``"rgb_array"``).

## Three views of one program

* :class:`PursuitGames` — ``num_games`` games stepped at once (arrays ``[games, pursuers, ...]``),
  each with its own generator, so game ``g`` reset with seed ``s`` is PettingZoo's game of
  seed ``s``;
* :func:`parallel_env` / :class:`PursuitEnv` — one game as a PettingZoo ``ParallelEnv``;
* :class:`PursuitVectorEnv` — a Gymnasium vector env of games (no autoreset) for the loop's
  populations: a game's observation is ``[n_pursuers, obs_range, obs_range, 3]``, its action
  ``MultiDiscrete([5] * n_pursuers)``, its reward the pursuers' sum, and
  ``info["agent_rewards"]`` ``[games, n_pursuers]`` every pursuer's own.

:func:`sisl_parallel_env` builds PettingZoo's own pursuit (``pettingzoo[sisl]``) with the same
arguments; :data:`THESIS_CONFIG` is the thesis' configuration as far as PettingZoo can express
it (see ``docs/results.md`` for where it differs).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space
from pettingzoo import ParallelEnv

from envs import _render
from envs._parallel import ParallelStep

__all__ = [
    "MOVES",
    "SISL_VERSION",
    "THESIS_CONFIG",
    "PursuitEnv",
    "PursuitGames",
    "PursuitVectorEnv",
    "parallel_env",
    "sisl_parallel_env",
]

#: the PettingZoo pursuit this module reproduces (``pettingzoo.sisl.pursuit_v6``, 1.28).
SISL_VERSION = "pursuit_v6"

#: the actions' moves (dx, dy), PettingZoo's ``DiscreteAgent.motion_range``.
MOVES = np.array([[-1, 0], [1, 0], [0, 1], [0, -1], [0, 0]])
#: the 4 neighbouring cells, PettingZoo's ``surround_mask``.
_NEIGHBOURS = MOVES[:4]

#: Salwala (2019) §3.1 and §5 as PettingZoo can express them: a 16×16 grid with the central
#: obstacle, 10 pursuers, 20 evaders, observation range 10, +5 a catch, +0.01 a tag, local
#: rewards. Ours: no step penalty (the thesis names none; PettingZoo's default is −0.1), 200
#: steps an episode (the thesis' DQN table), PettingZoo's ``surround`` rule for a catch.
THESIS_CONFIG: dict[str, Any] = {
    "x_size": 16,
    "y_size": 16,
    "n_pursuers": 10,
    "n_evaders": 20,
    "obs_range": 10,
    "catch_reward": 5.0,
    "tag_reward": 0.01,
    "urgency_reward": 0.0,
    "shared_reward": False,
    "surround": True,
    "max_cycles": 200,
}

_DEFAULTS: dict[str, Any] = {
    "x_size": 16,
    "y_size": 16,
    "max_cycles": 500,
    "shared_reward": True,
    "n_evaders": 30,
    "n_pursuers": 8,
    "obs_range": 7,
    "n_catch": 2,
    "freeze_evaders": False,
    "tag_reward": 0.01,
    "catch_reward": 5.0,
    "urgency_reward": -0.1,
    "surround": True,
    "constraint_window": 1.0,
    "center_box_size": None,
}


def sisl_parallel_env(**kwargs: Any) -> ParallelEnv:
    """PettingZoo's own pursuit (``pettingzoo.sisl.pursuit_v6``) with ``kwargs``.

    Needs the ``sisl`` extra of PettingZoo (``pip install "fuzzyrl[pursuit]"``: pygame-ce).
    """
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        from pettingzoo.sisl import pursuit_v6

    return pursuit_v6.parallel_env(**kwargs)


def obstacle_map(
    x_size: int, y_size: int, center_box_size: tuple[int, int] | None = None
) -> npt.NDArray[np.bool_]:
    """The obstacle cells ``[x_size, y_size]``, as PettingZoo's ``rectangle_map`` draws them."""
    walls = np.zeros((x_size, y_size), dtype=bool)
    if center_box_size is not None:
        if (
            not isinstance(center_box_size, tuple)
            or len(center_box_size) != 2
            or any(not isinstance(s, int) or isinstance(s, bool) for s in center_box_size)
        ):
            raise TypeError("center_box_size must be a tuple of two integers or None")
        w, h = center_box_size
        if w < 0 or h < 0:
            raise ValueError("center_box_size dimensions must be non-negative")
        if w > x_size or h > y_size:
            raise ValueError("center_box_size dimensions cannot exceed the map dimensions")
        if w == x_size and h == y_size:
            raise ValueError("center_box_size must leave at least one free grid cell")
        x0, y0 = (x_size - w) // 2, (y_size - h) // 2
        walls[x0 : x0 + w, y0 : y0 + h] = True
        return walls
    fx = np.arange(x_size) / x_size
    fy = np.arange(y_size) / y_size
    walls[:] = ((fx > 0.3) & (fx < 0.7))[:, None] & ((fy > 0.2) & (fy < 0.8))[None, :]
    return walls


class PursuitGames:
    """``num_games`` pursuit games stepped together (the rules: the module docstring).

    Positions are ``[games, agents, 2]`` integer arrays (x, y); an evader caught stays in its
    slot with ``evader_alive`` False, so the slots keep PettingZoo's evader order. Game ``g``
    draws from ``rngs[g]`` exactly what PettingZoo's game draws from its generator, in the same
    order, so that a game reset with seed ``s`` is PettingZoo's game of seed ``s`` step for step.

    Parameters
    ----------
    num_games
        How many games.
    **kwargs
        The arguments of the module docstring (PettingZoo's, with its defaults).
    """

    def __init__(self, num_games: int = 1, **kwargs: Any) -> None:
        unknown = sorted(set(kwargs) - set(_DEFAULTS))
        if unknown:
            raise TypeError(f"unknown pursuit arguments {unknown}: known are {sorted(_DEFAULTS)}")
        cfg = {**_DEFAULTS, **kwargs}
        self.config = cfg
        self.G = int(num_games)
        self.X, self.Y = int(cfg["x_size"]), int(cfg["y_size"])
        self.n_pursuers, self.n_evaders = int(cfg["n_pursuers"]), int(cfg["n_evaders"])
        self.obs_range = int(cfg["obs_range"])
        self.offset = int((self.obs_range - 1) / 2)
        self.max_cycles = int(cfg["max_cycles"])
        self.local_ratio = 1.0 - float(cfg["shared_reward"])
        self.tag_reward = float(cfg["tag_reward"])
        self.catch_reward = float(cfg["catch_reward"])
        self.urgency_reward = float(cfg["urgency_reward"])
        self.surround = bool(cfg["surround"])
        self.n_catch = cfg["n_catch"]
        self.freeze_evaders = bool(cfg["freeze_evaders"])
        self.constraint_window = float(cfg["constraint_window"])
        self.walls = obstacle_map(self.X, self.Y, cfg["center_box_size"])
        self._need = self._need_to_surround()
        self._destination = self._destinations()
        X, Y, R = self.X, self.Y, self.obs_range
        # padded grids for the observation windows: R cells of border on every side
        self.pad = R
        self._state = np.zeros((self.G, X + 2 * R, Y + 2 * R, 3), dtype=np.float32)
        self._state[..., 0] = 1.0
        self._state[:, R : R + X, R : R + Y, 0] = self.walls
        self._window = np.arange(R) - self.offset + R  # a window's cells, padded coordinates
        self._games = np.arange(self.G)
        self.rngs = [np.random.default_rng() for _ in range(self.G)]
        self.pursuers = np.zeros((self.G, self.n_pursuers, 2), dtype=np.int64)
        self.evaders = np.zeros((self.G, self.n_evaders, 2), dtype=np.int64)
        self.evader_alive = np.zeros((self.G, self.n_evaders), dtype=bool)
        self.frames = np.zeros(self.G, dtype=np.int64)

    # -- the rules -------------------------------------------------------------------------------
    def _need_to_surround(self) -> npt.NDArray[np.int64]:
        """PettingZoo's ``need_to_surround`` of every cell ``[X, Y]`` (its neighbour test skips
        row and column 0 when it looks for obstacles: kept)."""
        X, Y = self.X, self.Y
        x, y = np.meshgrid(np.arange(X), np.arange(Y), indexing="ij")
        need = 4 - ((x == 0) | (x == X - 1)) - ((y == 0) | (y == Y - 1))
        for dx, dy in _NEIGHBOURS:
            xn, yn = x + dx, y + dy
            looked = (xn > 0) & (xn < X) & (yn > 0) & (yn < Y)
            wall = np.zeros_like(looked)
            wall[looked] = self.walls[xn[looked], yn[looked]]
            need -= wall
        return need.astype(np.int64)

    def _destinations(self) -> npt.NDArray[np.int64]:
        """Where every action leads from every cell, ``[X, Y, 5, 2]`` (PettingZoo's
        ``DiscreteAgent.step``: a move off the grid or into the obstacle stays)."""
        x, y = np.meshgrid(np.arange(self.X), np.arange(self.Y), indexing="ij")
        here = np.stack([x, y], axis=-1)[:, :, None, :]
        new = here + MOVES[None, None]
        nx, ny = new[..., 0], new[..., 1]
        ok = (nx >= 0) & (nx < self.X) & (ny >= 0) & (ny < self.Y)
        ok[ok] = ~self.walls[nx[ok], ny[ok]]
        return np.where(ok[..., None], new, here)

    def _place(self, rng: np.random.Generator, n: int, bounds: tuple[int, int, int, int]) -> Any:
        """PettingZoo's ``create_agents(randinit=True)``: ``n`` cells by rejection."""
        xl, xu, yl, yu = bounds
        taken = np.zeros((self.X + 2, self.Y + 2), dtype=bool)
        cells = np.zeros((n, 2), dtype=np.int64)
        for i in range(n):
            while True:
                x, y = int(rng.integers(xl, xu)), int(rng.integers(yl, yu))
                if not self.walls[x, y] and not taken[x + 1, y + 1]:
                    break
            taken[x + 1, y + 1] = taken[x + 2, y + 1] = taken[x, y + 1] = True
            taken[x + 1, y + 2] = taken[x + 1, y] = True
            cells[i] = x, y
        return cells

    def reset(self, games: Sequence[int] | npt.NDArray[np.intp], seeds: Sequence[Any]) -> None:
        """Start new episodes in ``games``, re-seeding each game's generator with its seed (None:
        continue the generator)."""
        cw = self.constraint_window
        for g, seed in zip(games, seeds, strict=True):
            if seed is not None:
                self.rngs[g] = np.random.default_rng(seed)
            rng = self.rngs[g]
            xw, yw = rng.uniform(0.0, 1.0 - cw), rng.uniform(0.0, 1.0 - cw)
            bounds = (
                int(self.X * xw),
                int(self.X * (xw + cw)),
                int(self.Y * yw),
                int(self.Y * (yw + cw)),
            )
            self.pursuers[g] = self._place(rng, self.n_pursuers, bounds)
            self.evaders[g] = self._place(rng, self.n_evaders, bounds)
            self.evader_alive[g] = True
            self.frames[g] = 0

    def _counts(self, positions: npt.NDArray[np.int64], mask: Any = None) -> Any:
        """How many of ``positions[G, k, 2]`` (where ``mask``) stand on every cell ``[G, X, Y]``."""
        G, X, Y = self.G, self.X, self.Y
        flat = (self._games[:, None] * X + positions[..., 0]) * Y + positions[..., 1]
        if mask is not None:
            flat = flat[mask]
        return np.bincount(flat.ravel(), minlength=G * X * Y).reshape(G, X, Y)

    def _moved(self, positions: npt.NDArray[np.int64], actions: npt.NDArray[np.int64]) -> Any:
        """Positions after ``actions`` (a blocked move stays): a table lookup."""
        x, y = positions[..., 0], positions[..., 1]
        return self._destination[x, y, actions]

    def _neighbour_sum(self, counts: npt.NDArray[Any], clip: bool) -> npt.NDArray[Any]:
        """Σ over the 4 neighbours of every cell of ``counts[G, X, Y]``: neighbours off the grid
        clipped onto it (``clip``) or counting 0."""
        X, Y = self.X, self.Y
        if clip:
            xs, ys = np.arange(X), np.arange(Y)
            shifted = (
                counts[:, np.clip(xs + dx, 0, X - 1)][:, :, np.clip(ys + dy, 0, Y - 1)]
                for dx, dy in _NEIGHBOURS
            )
        else:
            padded = np.pad(counts, ((0, 0), (1, 1), (1, 1)))
            shifted = (
                padded[:, 1 + dx : 1 + dx + X, 1 + dy : 1 + dy + Y] for dx, dy in _NEIGHBOURS
            )
        return sum(shifted, np.zeros_like(counts))

    def _mix(self, rewards: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Local and shared rewards, as PettingZoo mixes them (local ones: as they are)."""
        if self.local_ratio == 1.0:
            return rewards
        return self.local_ratio * rewards + (1 - self.local_ratio) * rewards.mean(
            axis=1, keepdims=True
        )

    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """One step of every game: ``actions[G, n_pursuers]`` → rewards ``[G, n_pursuers]``,
        terminated ``[G]``, truncated ``[G]`` (observations: :meth:`observations`)."""
        actions = np.asarray(actions)
        if actions.shape != (self.G, self.n_pursuers) or not np.issubdtype(
            actions.dtype, np.integer
        ):
            raise ValueError(
                f"actions must be integers of shape {(self.G, self.n_pursuers)}, "
                f"got {actions.dtype} {actions.shape}"
            )
        if actions.size and (actions.min() < 0 or actions.max() >= len(MOVES)):
            raise ValueError(f"actions must be in 0..{len(MOVES) - 1}")
        n, G = self.n_pursuers, self.G
        games = self._games[:, None]
        # tags: evaders on the 4 (clipped) neighbours of every cell, before anything is caught
        tags = self.tag_reward * self._neighbour_sum(
            self._counts(self.evaders, self.evader_alive), clip=True
        )
        rewards = np.zeros((G, n))
        P = self.pursuers
        for j in range(n):
            P[:, j] = self._moved(P[:, j], actions[:, j])
            r = tags[games, P[..., 0], P[..., 1]] / n
            if j == n - 1:
                r += self.catch_reward * self._catch()
                r += self.urgency_reward
            rewards += self._mix(r)
        if not self.freeze_evaders:
            self._move_evaders()
        self.frames += 1
        truncated = self.frames >= self.max_cycles
        terminated = ~truncated & ~self.evader_alive.any(axis=1)
        return rewards, terminated, truncated

    def _catch(self) -> npt.NDArray[np.bool_]:
        """Remove the evaders caught; which pursuers caught one ``[G, n_pursuers]``."""
        games = self._games[:, None]
        E, alive, P = self.evaders, self.evader_alive, self.pursuers
        pursuer_counts = self._counts(P)
        if self.surround:
            occupied = self._neighbour_sum((pursuer_counts > 0).astype(np.int64), clip=False)
            ex, ey = E[..., 0], E[..., 1]
            caught = alive & (occupied[games, ex, ey] == self._need[ex, ey])
            near = self._neighbour_sum(self._counts(E, caught), clip=False)
        else:
            caught = alive & (pursuer_counts[games, E[..., 0], E[..., 1]] >= self.n_catch)
            near = self._counts(E, caught)
        self.evader_alive = alive & ~caught
        return near[games, P[..., 0], P[..., 1]] > 0

    def _move_evaders(self) -> None:
        """Every remaining evader's random move, drawn in evader order from its game's generator."""
        alive = self.evader_alive
        counts = alive.sum(axis=1)
        if not counts.any():
            return
        draws = [
            rng.integers(len(MOVES), size=k)
            for rng, k in zip(self.rngs, counts.tolist(), strict=True)
        ]
        actions = np.zeros(alive.shape, dtype=np.int64)
        actions[alive] = np.concatenate(draws)
        self.evaders[alive] = self._moved(self.evaders[alive], actions[alive])

    # -- what the pursuers see ---------------------------------------------------------------------
    def _fill_state(self) -> None:
        R, X, Y = self.pad, self.X, self.Y
        self._state[:, R : R + X, R : R + Y, 1] = self._counts(self.pursuers)
        self._state[:, R : R + X, R : R + Y, 2] = self._counts(self.evaders, self.evader_alive)

    def observations(self) -> npt.NDArray[np.float32]:
        """Every pursuer's window ``[G, n_pursuers, obs_range, obs_range, 3]`` (``[y, x, c]``)."""
        self._fill_state()
        P, w = self.pursuers, self._window
        xi = P[:, :, 0, None, None] + w[None, None, None, :]  # [G, n, 1, R]: columns are x
        yi = P[:, :, 1, None, None] + w[None, None, :, None]  # [G, n, R, 1]: rows are y
        obs = self._state[self._games[:, None, None, None], xi, yi]
        if self.obs_range % 2 == 0:  # the row and column beyond the window: "off the grid"
            obs[:, :, -1, :] = obs[:, :, :, -1] = (1.0, 0.0, 0.0)
        return obs

    def states(self) -> npt.NDArray[np.float32]:
        """The whole grid of every game ``[G, y_size, x_size, 3]``."""
        self._fill_state()
        R, X, Y = self.pad, self.X, self.Y
        return np.swapaxes(self._state[:, R : R + X, R : R + Y], 1, 2).copy()

    def draw(self, g: int, cell: int = 24) -> npt.NDArray[np.uint8]:
        """An ``rgb_array`` frame of game ``g`` (PettingZoo's colours: obstacle white, pursuers
        red, evaders blue, the pursuers' windows orange)."""
        X, Y = self.X, self.Y
        canvas = _render.blank(X * cell, Y * cell, (0, 0, 0))
        for x, y in zip(*np.nonzero(self.walls), strict=True):
            _render.fill_rect(
                canvas, x * cell, y * cell, (x + 1) * cell, (y + 1) * cell, (255,) * 3
            )
        seen = np.zeros(canvas.shape[:2], dtype=bool)
        for x, y in self.pursuers[g]:
            lo, hi = -self.offset, self.obs_range - self.offset
            rows = slice(max((y + lo) * cell, 0), max((y + hi) * cell, 0))
            cols = slice(max((x + lo) * cell, 0), max((x + hi) * cell, 0))
            seen[rows, cols] = True
        canvas[seen] = (canvas[seen] * 0.5 + np.array([255, 152, 72]) * 0.5).astype(np.uint8)
        m = cell // 10
        evaders = self.evaders[g][self.evader_alive[g]]
        for (x, y), colour in [(p, (0, 0, 255)) for p in evaders] + [
            (p, (255, 0, 0)) for p in self.pursuers[g]
        ]:
            _render.fill_rect(
                canvas, x * cell + m, y * cell + m, (x + 1) * cell - m, (y + 1) * cell - m, colour
            )
        return canvas

    # -- spaces ------------------------------------------------------------------------------------
    def observation_space(self) -> spaces.Box:
        """One pursuer's observation space (PettingZoo's)."""
        R = self.obs_range
        high = max(self.n_pursuers, self.n_evaders)
        return spaces.Box(low=0, high=high, shape=(R, R, 3), dtype=np.float32)

    def state_space(self) -> spaces.Box:
        """The state's space (PettingZoo's)."""
        high = max(self.n_pursuers, self.n_evaders)
        return spaces.Box(low=0, high=high, shape=(self.Y, self.X, 3), dtype=np.float32)


def parallel_env(**kwargs: Any) -> PursuitEnv:
    """Create a :class:`PursuitEnv` (PettingZoo ``ParallelEnv``); see the module for the
    arguments."""
    return PursuitEnv(**kwargs)


class PursuitEnv(ParallelEnv[str, npt.NDArray[np.float32], int]):
    """One native pursuit game as a PettingZoo ``ParallelEnv``, agents ``pursuer_0 …``: step for
    step PettingZoo's ``pursuit_v6.parallel_env`` of the same arguments and seeds."""

    metadata: dict[str, Any] = {
        "render_modes": ["rgb_array"],
        "name": "pursuit_v0",
        "is_parallelizable": True,
    }

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unsupported render_mode {render_mode!r}")
        self.render_mode = render_mode
        self.games = PursuitGames(1, **kwargs)
        self.possible_agents = [f"pursuer_{i}" for i in range(self.games.n_pursuers)]
        self.agents: list[str] = []
        self._obs_space = self.games.observation_space()
        self._action_space = spaces.Discrete(len(MOVES))
        self.state_space = self.games.state_space()

    def observation_space(self, agent: str) -> spaces.Box:
        """Every pursuer's (fixed) observation space."""
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        """Every pursuer's (fixed) action space."""
        return self._action_space

    def _observations(self) -> dict[str, npt.NDArray[np.float32]]:
        return dict(zip(self.possible_agents, self.games.observations()[0], strict=True))

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, npt.NDArray[np.float32]], dict[str, dict[str, Any]]]:
        """Start an episode; ``seed`` re-creates the generator, otherwise it continues."""
        self.games.reset([0], [seed])
        self.agents = list(self.possible_agents)
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions: dict[str, int]) -> ParallelStep[npt.NDArray[np.float32]]:
        """Every pursuer's action at once (all must act)."""
        missing = set(self.possible_agents) - set(actions)
        if missing or not self.agents:
            raise ValueError(
                f"no action for {sorted(missing)}" if missing else "the episode is over: reset"
            )
        a = np.array([[int(actions[agent]) for agent in self.possible_agents]])
        rewards, terminated, truncated = self.games.step(a)
        agents = self.possible_agents
        te, tr = bool(terminated[0]), bool(truncated[0])
        if te or tr:
            self.agents = []
        return (
            self._observations(),
            dict(zip(agents, rewards[0].tolist(), strict=True)),
            dict.fromkeys(agents, te),
            dict.fromkeys(agents, tr),
            {agent: {} for agent in agents},
        )

    def state(self) -> npt.NDArray[np.float32]:
        """The whole grid ``(y_size, x_size, 3)``."""
        return self.games.states()[0]

    def render(self) -> npt.NDArray[np.uint8] | None:
        """An ``rgb_array`` frame (``render_mode="rgb_array"``), else None."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode")
            return None
        return self.games.draw(0)

    def close(self) -> None:
        """Nothing to release."""


class PursuitVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` native pursuit games as a Gymnasium vector env without autoreset.

    Sub-env ``i`` is game ``i``: observation ``[n_pursuers, obs_range, obs_range, 3]``, action
    ``MultiDiscrete([5] * n_pursuers)``, reward the pursuers' sum, ``info["agent_rewards"]``
    ``[num_envs, n_pursuers]`` every pursuer's own. Nothing resets by itself: the caller resets
    the games it chooses with ``reset(seed=[...], options={"reset_mask": mask})`` (the loop's
    populations), and a game stepped after its episode ended raises.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.DISABLED}

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        self.games = PursuitGames(num_envs, **kwargs)
        self.num_envs = int(num_envs)
        #: the pursuers of every game (the columns of ``info["agent_rewards"]``)
        self.possible_agents = [f"pursuer_{i}" for i in range(self.games.n_pursuers)]
        n, R = self.games.n_pursuers, self.games.obs_range
        high = max(self.games.n_pursuers, self.games.n_evaders)
        self.single_observation_space = spaces.Box(0, high, (n, R, R, 3), np.float32)
        self.single_action_space = spaces.MultiDiscrete([len(MOVES)] * n)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._over = np.ones(self.num_envs, dtype=bool)

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        """Reset the games of ``options["reset_mask"]`` (all by default), game ``i`` with
        ``seed[i]`` (an int: ``seed + i``)."""
        mask = np.ones(self.num_envs, dtype=bool)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
        if seed is None or isinstance(seed, int | np.integer):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
        games = mask.nonzero()[0]
        self.games.reset(games, [seeds[g] for g in games])
        self._over[games] = False
        return self.games.observations(), {}

    def step(self, actions: npt.ArrayLike) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        """Step every game; a game whose episode is over must be reset first."""
        if self._over.any():
            raise ValueError(f"games {self._over.nonzero()[0].tolist()} must be reset first")
        rewards, terminated, truncated = self.games.step(actions)
        self._over = terminated | truncated
        info = {"agent_rewards": rewards}
        return self.games.observations(), rewards.sum(axis=1), terminated, truncated, info
