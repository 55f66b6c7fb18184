"""Level-based foraging (the ``lbforaging`` 2.0 package) as a PettingZoo parallel env.

Description
    Christianos, Schäfer & Albrecht's level-based foraging ("Shared experience actor-critic for
    multi-agent reinforcement learning", NeurIPS 2020; the package ``lbforaging``): ``players``
    agents and up to ``max_num_food`` foods on a ``field_size`` × ``field_size`` grid; agents
    and foods have levels, and a group of agents standing next to a food loads it when they all
    choose LOAD and their levels add up to at least the food's. The world is
    ``lbforaging.foraging.ForagingEnv`` itself — its spawning, moves, collisions, loading and
    observations are the package's; this module only translates it to PettingZoo's API.

What the wrapper changes (the package's Gymnasium env fails ``check_env``)
    * Rewards: the package returns one list for all agents; here a dict ``{agent: float}``.
    * Episode end: the package reports the step limit as *termination* (``done``) and never
      truncates; here the episode *terminates* only when every food is loaded, and is
      *truncated* at ``max_episode_steps`` (Gymnasium's semantics: a time limit is bootstrapped
      through, an end of the task is not).
    * Randomness: every draw comes from the package env's ``np_random``, which ``reset(seed)``
      re-creates (Gymnasium's ``Env.reset``); the package's own ``seed()`` (which leaves
      ``np_random`` stale, the generator ``check_env`` finds "not properly updated") is never
      called. ``reset(seed=None)`` continues the generator. The package places the new episode's
      agents by checking cells against every agent's position, the previous episode's included
      (the last agent cannot go where the first stood when the last episode ended): the wrapper
      forgets those positions first, so that a reset depends on its seed alone.
    * Agents: named ``player_0 … player_{n-1}``; an action outside ``Discrete(6)`` raises
      ``ValueError`` (the package turns it into NONE silently; an invalid *move*, e.g. into a
      wall, is still a NONE there, as in the package).
    * Optional reward shaping (off by default, every reward then exactly the package's).

Action Space
    ``Discrete(6)`` per agent: 0 NONE, 1 NORTH, 2 SOUTH, 3 WEST, 4 EAST, 5 LOAD (the package's).

Observation Space
    The package's vector observation (``grid_observation=False``): ``(row, col, level)`` of
    every food (``-1, -1, 0`` once loaded), then of every agent, the observer first; a
    ``Box(float32)`` whose bounds are the package's. ``sight`` (default: the whole field) limits
    what an agent sees.

Rewards
    The package's (``normalize_reward``: an agent's share of a loaded food is
    ``level_i · food_level / (Σ levels of the loaders · Σ levels of all foods spawned)``, so the
    agents' returns add up to at most 1 an episode), times ``reward_scale``, minus
    ``move_penalty`` for every chosen move (NORTH/SOUTH/WEST/EAST) and ``stay_penalty`` for every
    NONE or LOAD, plus ``proximity_bonus`` to every agent when the two agents' Manhattan
    distance is below ``proximity_distance`` (two agents only). ``shaping=True`` sets the
    forced-cooperation shaping of the level-based-foraging report (seed ``002``, §4.3: the item
    reward 100, "a reward of 0.5 for both agents if the distance between them is less than 4",
    "penalty for moving is increased to 2, but penalty for staying ... kept at 1"). A LOAD counts
    as a stay (ours: the agent does not move). The package's reward of the step is in
    ``infos[agent]["lbf_reward"]``, and the package's return of the episode so far, summed over
    the agents, in :attr:`LBFParallelEnv.lbf_return` — the return of the report's figures 10–13
    (at most 1).

Starting State
    The package's: agents on random empty cells with random levels in
    ``[min_player_level, max_player_level]``, foods on random inner cells away from each other;
    a food's level is drawn in ``[min_food_level, max_food_level]`` (``max_food_level`` None: the
    sum of the three lowest agent levels); a level argument may be a list (one level an agent or
    a food: the report's agents of levels 1 and 2 are ``min_player_level=[1, 2]``,
    ``max_player_level=[1, 2]``, the package permuting them); ``force_coop=True`` gives every
    food the maximal level (no agent loads one alone).

Episode End
    Terminated when every food is loaded; truncated after ``max_episode_steps`` steps.

Arguments
    ``parallel_env(players=2, field_size=8, max_num_food=2, min_player_level=1,
    max_player_level=2, min_food_level=1, max_food_level=None, sight=None,
    max_episode_steps=50, force_coop=False, normalize_reward=True, penalty=0.0,
    reward_scale=1.0, move_penalty=0.0, stay_penalty=0.0, proximity_bonus=0.0,
    proximity_distance=4, shaping=False, render_mode=None)`` — the defaults are the package's
    ``Foraging-8x8-2p-2f-v3``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from envs._parallel import ParallelStep

__all__ = ["FORCED_COOP_SHAPING", "LBFParallelEnv", "parallel_env"]

#: the report's forced-cooperation shaping (seed ``002``, §4.3).
FORCED_COOP_SHAPING = {
    "reward_scale": 100.0,
    "move_penalty": 2.0,
    "stay_penalty": 1.0,
    "proximity_bonus": 0.5,
    "proximity_distance": 4,
}
_MOVES = (1, 2, 3, 4)  # NORTH, SOUTH, WEST, EAST


def parallel_env(**kwargs: Any) -> LBFParallelEnv:
    """A level-based foraging env (module docstring for the arguments)."""
    return LBFParallelEnv(**kwargs)


class LBFParallelEnv(ParallelEnv[str, np.ndarray, int]):
    """``lbforaging.foraging.ForagingEnv`` behind PettingZoo's parallel API (module docstring)."""

    metadata = {"render_modes": [], "name": "lbforaging_v0", "is_parallelizable": True}

    def __init__(
        self,
        players: int = 2,
        field_size: int = 8,
        max_num_food: int = 2,
        min_player_level: int | list[int] = 1,
        max_player_level: int | list[int] = 2,
        min_food_level: int | list[int] = 1,
        max_food_level: int | list[int] | None = None,
        sight: int | None = None,
        max_episode_steps: int = 50,
        force_coop: bool = False,
        normalize_reward: bool = True,
        penalty: float = 0.0,
        reward_scale: float = 1.0,
        move_penalty: float = 0.0,
        stay_penalty: float = 0.0,
        proximity_bonus: float = 0.0,
        proximity_distance: int = 4,
        shaping: bool = False,
        render_mode: str | None = None,
    ) -> None:
        from lbforaging.foraging.environment import ForagingEnv

        if render_mode is not None:
            raise ValueError(f"unsupported render_mode {render_mode!r}")
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be at least 1, got {max_episode_steps}")
        if shaping:
            reward_scale, move_penalty, stay_penalty, proximity_bonus, proximity_distance = (
                FORCED_COOP_SHAPING[k]
                for k in (
                    "reward_scale",
                    "move_penalty",
                    "stay_penalty",
                    "proximity_bonus",
                    "proximity_distance",
                )
            )
        if proximity_bonus and players != 2:
            raise ValueError(f"the proximity bonus is for two agents, got {players}")
        self.render_mode = render_mode
        self.max_episode_steps = int(max_episode_steps)
        self.reward_scale = float(reward_scale)
        self.move_penalty = float(move_penalty)
        self.stay_penalty = float(stay_penalty)
        self.proximity_bonus = float(proximity_bonus)
        self.proximity_distance = int(proximity_distance)
        # the package's own step limit is never reached: the wrapper truncates first
        self.lbf = ForagingEnv(
            players=players,
            min_player_level=min_player_level,
            max_player_level=max_player_level,
            min_food_level=min_food_level,
            max_food_level=max_food_level,
            field_size=(field_size, field_size),
            max_num_food=max_num_food,
            sight=field_size if sight is None else sight,
            max_episode_steps=self.max_episode_steps + 1,
            force_coop=force_coop,
            normalize_reward=normalize_reward,
            penalty=penalty,
        )
        self.possible_agents = [f"player_{i}" for i in range(players)]
        self.agents: list[str] = []
        self.observation_spaces = {
            a: self.lbf.observation_space[i] for i, a in enumerate(self.possible_agents)
        }
        self.action_spaces = {a: spaces.Discrete(6) for a in self.possible_agents}
        self.steps = 0
        #: the package's return of the episode so far, summed over the agents (at most 1)
        self.lbf_return = 0.0

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self.action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        for player in self.lbf.players:  # the last episode's positions must not matter
            player.position = None
        obs, _ = self.lbf.reset(seed=seed)
        self.agents = list(self.possible_agents)
        self.steps = 0
        self.lbf_return = 0.0
        return dict(zip(self.agents, obs, strict=True)), {a: {} for a in self.agents}

    def step(self, actions: dict[str, int]) -> ParallelStep[np.ndarray]:
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        missing = set(self.agents) - set(actions)
        if missing:
            raise ValueError(f"no action for {sorted(missing)}")
        chosen = []
        for a in self.agents:
            act = actions[a]
            if not self.action_spaces[a].contains(act):
                raise ValueError(f"invalid action {act!r} for {a}: an integer in [0, 6)")
            chosen.append(int(act))
        obs, lbf_rewards, _, _, _ = self.lbf.step(chosen)
        self.steps += 1
        terminated = bool(self.lbf.field.sum() == 0)
        truncated = not terminated and self.steps >= self.max_episode_steps
        rewards = self._shaped(chosen, lbf_rewards)
        self.lbf_return += float(sum(lbf_rewards))
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (
            dict(zip(agents, obs, strict=True)),
            dict(zip(agents, rewards, strict=True)),
            dict.fromkeys(agents, terminated),
            dict.fromkeys(agents, truncated),
            {a: {"lbf_reward": float(r)} for a, r in zip(agents, lbf_rewards, strict=True)},
        )

    def _shaped(self, actions: list[int], lbf_rewards: list[float]) -> list[float]:
        rewards = [
            self.reward_scale * float(r) - (self.move_penalty if a in _MOVES else self.stay_penalty)
            for a, r in zip(actions, lbf_rewards, strict=True)
        ]
        if self.proximity_bonus:
            (r0, c0), (r1, c1) = (p.position for p in self.lbf.players)
            if abs(r0 - r1) + abs(c0 - c1) < self.proximity_distance:
                rewards = [r + self.proximity_bonus for r in rewards]
        return rewards

    def render(self) -> None:
        """Nothing is drawn (the package's renderer needs a display)."""

    def close(self) -> None:
        self.lbf.close()
