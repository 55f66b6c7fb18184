"""Two agents who must both stand on the item (task (b) of the level-based-foraging report).

Description
-----------
The multi-agent task of the level-based-foraging report (seed ``002``, §4.2): two agents and an
item on a ``size`` × ``size`` grid; "both of them have to occupy the same square as the item for
it to be automatically collected". Both agents see the same state. ``state="positions"`` is the
report's: "a tuple of the coordinates of the two agents and the item", ``(size²)³`` states (the
report's 8 × 8 grid: 262 144, times its 16 joint actions the 4 194 304 values of its table).
``state="offsets"`` (ours) is where the item is from each agent, ``(dx₀, dy₀, dx₁, dy₁)``,
``(2·size − 1)⁴`` states: the same information but for the walls, which an agent that moves
towards the item never meets.

Action Space
------------
``Discrete(4)`` per agent, the moves of :mod:`envs.grid_item` (up, down, left, right); a move
into a wall leaves the agent where it is; both agents may stand on one cell.

Observation Space
-----------------
``Discrete(n_states)``, the same state index for both agents (mixed radix, C order: for
``positions`` ``((agent₀ · size² + agent₁) · size² + item)`` with a cell ``y · size + x``; for
``offsets`` the four offsets shifted by ``size − 1``, the last fastest).

Rewards
-------
Each agent: −1 a step, +25 (instead) on the step on which both stand on the item (the single-agent
task's rewards, shared: the task is fully cooperative).

Starting State
--------------
The two agents and the item on three different uniformly random cells (ours).

Episode End
-----------
Terminated when both agents stand on the item; truncated after ``max_cycles`` steps.

Arguments
---------
``size=8, state="positions", max_cycles=100, step_reward=-1.0, item_reward=25.0``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from envs._parallel import ParallelStep
from envs.grid_item import MOVES, draw_cells

__all__ = ["STATES", "JointItemEnv", "parallel_env"]

#: the state encodings.
STATES = ("positions", "offsets")


def parallel_env(**kwargs: Any) -> JointItemEnv:
    """The two-agent item task (module docstring for the arguments)."""
    return JointItemEnv(**kwargs)


class JointItemEnv(ParallelEnv[str, int, int]):
    """The report's two-agent item collection (module docstring)."""

    metadata = {"render_modes": [], "name": "joint_item_v0", "is_parallelizable": True}

    def __init__(
        self,
        size: int = 8,
        state: str = "positions",
        max_cycles: int = 100,
        step_reward: float = -1.0,
        item_reward: float = 25.0,
        render_mode: str | None = None,
    ) -> None:
        if size < 2:
            raise ValueError(f"size must be at least 2, got {size}")
        if state not in STATES:
            raise ValueError(f"unknown state '{state}': one of {', '.join(STATES)}")
        if max_cycles < 1:
            raise ValueError(f"max_cycles must be at least 1, got {max_cycles}")
        if render_mode is not None:
            raise ValueError(f"unsupported render_mode {render_mode!r}")
        self.size = int(size)
        self.state_kind = state
        self.max_cycles = int(max_cycles)
        self.step_reward = float(step_reward)
        self.item_reward = float(item_reward)
        self.render_mode = render_mode
        self.possible_agents = ["player_0", "player_1"]
        self.agents: list[str] = []
        cells = self.size * self.size
        self._radix = (cells,) * 3 if state == "positions" else (2 * self.size - 1,) * 4
        self.n_states = int(np.prod(self._radix))
        self.observation_spaces = {a: spaces.Discrete(self.n_states) for a in self.possible_agents}
        self.action_spaces = {a: spaces.Discrete(4) for a in self.possible_agents}
        self.rng = np.random.default_rng()
        self.positions = np.zeros((2, 2), dtype=np.intp)  #: the agents' cells, (x, y)
        self.item = np.zeros(2, dtype=np.intp)
        self.cycle = 0

    def observation_space(self, agent: str) -> spaces.Discrete:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self.action_spaces[agent]

    def state(self) -> int:
        """The state index both agents observe."""
        if self.state_kind == "positions":
            cells = [p[1] * self.size + p[0] for p in (*self.positions, self.item)]
        else:
            cells = list((self.item - self.positions).ravel() + self.size - 1)
        return int(np.ravel_multi_index(tuple(cells), self._radix))

    def _observe(self) -> dict[str, int]:
        x = self.state()
        return dict.fromkeys(self.agents, x)

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, int], dict[str, dict[str, Any]]]:
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        cells = draw_cells(self.rng, self.size, 3)
        self.positions, self.item = cells[:2].copy(), cells[2].copy()
        self.agents = list(self.possible_agents)
        self.cycle = 0
        return self._observe(), {a: {} for a in self.agents}

    def step(self, actions: dict[str, int]) -> ParallelStep[int]:
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        for i, a in enumerate(self.possible_agents):
            if a not in actions:
                raise ValueError(f"no action for {a}")
            if not self.action_spaces[a].contains(actions[a]):
                raise ValueError(f"invalid action {actions[a]!r} for {a}: an integer in [0, 4)")
            self.positions[i] = np.clip(
                self.positions[i] + MOVES[int(actions[a])], 0, self.size - 1
            )
        self.cycle += 1
        terminated = bool((self.positions == self.item).all())
        truncated = not terminated and self.cycle >= self.max_cycles
        reward = self.item_reward if terminated else self.step_reward
        obs = self._observe()
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (
            obs,
            dict.fromkeys(agents, reward),
            dict.fromkeys(agents, terminated),
            dict.fromkeys(agents, truncated),
            {a: {} for a in agents},
        )

    def render(self) -> None:
        """Nothing is drawn."""

    def close(self) -> None:
        """Nothing to release."""
