"""The PettingZoo bookkeeping shared by the envs: the base of the tileworld and sensor-allocation
envs, and the check of a joint action of ``Discrete`` actions (the games' envs)."""

from __future__ import annotations

import copy
from abc import abstractmethod
from typing import Any, Generic, TypeVar

import gymnasium
import numpy as np
import numpy.typing as npt
from pettingzoo import ParallelEnv

from envs._actions import space_action

ActionT = TypeVar("ActionT")
ObsT = TypeVar("ObsT")
#: what ``ParallelEnv.step`` returns, an agent's observation being an ``ObsT``: observations,
#: rewards, terminations, truncations and infos, each a dict keyed by agent name.
ParallelStep = tuple[
    dict[str, ObsT], dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict[str, Any]]
]


def discrete_joint_action(env: ParallelEnv, actions: dict[str, Any]) -> list[int]:
    """Every player's action, in ``possible_agents`` order, checked: a step needs live agents
    (not before ``reset`` nor after the end), every live agent must act, and each action must
    lie in its agent's ``Discrete`` space (``space.contains``: no float, bool or string)."""
    if not env.agents:
        raise RuntimeError(
            f"{type(env).__name__}.step: no live agents (before reset() or after the episode "
            "ended): call reset()"
        )
    missing = [a for a in env.agents if a not in actions]
    if missing:
        raise ValueError(f"no action for {missing}")
    return [space_action(env.action_space(a), actions[a], a) for a in env.possible_agents]


Observation = dict[str, np.ndarray]


class PotentialParallelEnv(ParallelEnv[str, Observation, ActionT], Generic[ActionT]):
    """A ParallelEnv of identical agents that live for ``max_cycles`` steps (no termination).

    Subclasses build the world in :meth:`_reset_world`, advance it in :meth:`_step_world`
    (returning one reward per agent, in ``possible_agents`` order), describe the agents' views in
    :meth:`_observe_all` (all at once, vectorised) and draw the world in :meth:`_draw`.
    Randomness comes only from ``self.rng``, a ``numpy.random.Generator`` re-created by
    ``reset(seed=...)``.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "is_parallelizable": True}

    def __init__(
        self,
        agent_prefix: str,
        n_agents: int,
        observation_space: gymnasium.spaces.Dict,
        action_space: gymnasium.spaces.Space[ActionT],
        max_cycles: int,
        render_mode: str | None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unsupported render_mode {render_mode!r}")
        self.possible_agents = [f"{agent_prefix}_{i}" for i in range(n_agents)]
        self.agents: list[str] = []
        self.max_cycles = max_cycles
        self.render_mode = render_mode
        self.rng = np.random.default_rng()
        self.cycle = 0
        self.observation_spaces = {
            a: copy.deepcopy(observation_space) for a in self.possible_agents
        }
        self.action_spaces = {a: copy.deepcopy(action_space) for a in self.possible_agents}

    def observation_space(self, agent: str) -> gymnasium.spaces.Dict:
        """The (per-agent, fixed) observation space."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Space[ActionT]:
        """The (per-agent, fixed) action space."""
        return self.action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Observation], dict[str, dict[str, Any]]]:
        """Start an episode; ``seed`` re-creates the generator, otherwise it continues."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.agents = list(self.possible_agents)
        self.cycle = 0
        self._reset_world()
        return self.observations(), {agent: {} for agent in self.agents}

    def step(self, actions: dict[str, ActionT]) -> ParallelStep[Observation]:
        """Apply every live agent's action at once (all agents must act, each an action of its
        space; a step before ``reset`` or after the episode ended is refused)."""
        if not self.agents:
            raise RuntimeError(
                f"{type(self).__name__}.step: no live agents (before reset() or after the "
                "episode ended): call reset()"
            )
        missing = set(self.agents) - set(actions)
        if missing:
            raise ValueError(f"no action for {sorted(missing)}")
        for agent in self.agents:
            space_action(self.action_spaces[agent], actions[agent], agent)
        rewards = self._step_world([actions[agent] for agent in self.possible_agents])
        self.cycle += 1
        truncated = self.cycle >= self.max_cycles
        observations = self.observations()
        agents = self.agents
        if truncated:
            self.agents = []
        return (
            observations,
            {agent: float(rewards[i]) for i, agent in enumerate(agents)},
            dict.fromkeys(agents, False),
            dict.fromkeys(agents, truncated),
            {agent: {} for agent in agents},
        )

    def render(self) -> npt.NDArray[np.uint8] | None:
        """An ``rgb_array`` frame of the world (``render_mode="rgb_array"``), else None."""
        if self.render_mode is None:
            return None
        return self._draw()

    def close(self) -> None:
        """Nothing to release."""

    def observations(self) -> dict[str, Observation]:
        """The current observation of every agent (what ``reset`` and ``step`` return)."""
        return dict(zip(self.possible_agents, self._observe_all(), strict=True))

    @abstractmethod
    def _reset_world(self) -> None:
        """Draw the starting world from ``self.rng``."""

    @abstractmethod
    def _step_world(self, actions: list[ActionT]) -> npt.NDArray[np.float64]:
        """Advance the world one step; return the agents' rewards."""

    @abstractmethod
    def _observe_all(self) -> list[Observation]:
        """The observations of all agents, in ``possible_agents`` order."""

    @abstractmethod
    def _draw(self) -> npt.NDArray[np.uint8]:
        """An ``rgb_array`` frame."""
