"""The PettingZoo parallel loop: drives a ``ParallelEnv`` with a :class:`Team` of agents.

:func:`fuzzyrl.train.loop.run` drives one Gymnasium agent; a multi-agent env asks every live agent
for an action at once and answers with per-agent dicts. One step here::

    actions = team.act(observations)              # or team.predict(observations) when testing
    next_observations, rewards, terminations, truncations, infos = env.step(actions)
    team.observe(observations, actions, rewards, next_observations, terminations, truncations)

A :class:`Runner` keeps one env and one team across calls, so that a protocol can train for some
steps and then test, without learning, on the steps that follow in the *same* episode (the MAC-FRL
tileworld protocol: 1 000 training steps, then 100 test steps). When an episode ends (every agent
terminated or truncated) the next call resets the env with
:func:`~fuzzyrl.train.loop.episode_seed` ``(seed, k, stream)``, so a run depends only on its seed
(``stream`` 0 for training, 1 for evaluation, as in the single-agent loop).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from fuzzyrl.train.loop import episode_seed

Observations = dict[str, Any]

__all__ = ["Runner", "Team"]


class Team(Protocol):
    """What the loop needs from the learners of a multi-agent env (one object for all agents)."""

    def on_episode_start(self, observations: Observations) -> None:
        """An episode begins (reset eligibility traces and the like)."""

    def act(self, observations: Observations) -> dict[str, Any]:
        """One action per live agent, exploration included (used while learning)."""

    def observe(
        self,
        observations: Observations,
        actions: dict[str, Any],
        rewards: dict[str, float],
        next_observations: Observations,
        terminations: dict[str, bool],
        truncations: dict[str, bool],
    ) -> None:
        """Learn from one joint transition (Gymnasium's terminated/truncated semantics)."""

    def predict(self, observations: Observations) -> dict[str, Any]:
        """One action per live agent, without exploration or learning (used when testing)."""


class Runner:
    """Steps a PettingZoo ``ParallelEnv`` with a :class:`Team`, across calls and episodes.

    Parameters
    ----------
    team
        The learners.
    env
        The ``ParallelEnv``; its ``possible_agents`` order is the column order of the rewards.
    seed
        Seeds the env's resets (:func:`~fuzzyrl.train.loop.episode_seed`).
    stream
        0 for a training run, 1 for an evaluation run (independent resets).
    """

    def __init__(self, team: Team, env: Any, seed: int, stream: int = 0) -> None:
        self.team = team
        self.env = env
        self.seed = int(seed)
        self.stream = int(stream)
        self.episodes = 0
        self.steps = 0
        self._observations: Observations | None = None

    def _reset(self) -> Observations:
        observations, _ = self.env.reset(
            seed=episode_seed(self.seed, self.episodes, stream=self.stream)
        )
        self.episodes += 1
        self.team.on_episode_start(observations)
        return observations

    def run(self, steps: int, learn: bool) -> np.ndarray:
        """Play ``steps`` joint steps; return the rewards, ``[steps, n_agents]`` (0 once dead).

        ``learn=True`` acts with :meth:`Team.act` and calls :meth:`Team.observe`; ``learn=False``
        acts with :meth:`Team.predict` and learns nothing. The episode in progress continues from
        the previous call; a new one starts (reset) whenever the env has no live agent left.
        """
        agents = list(self.env.possible_agents)
        rewards = np.zeros((int(steps), len(agents)))
        observations = self._observations
        for t in range(int(steps)):
            if observations is None or not self.env.agents:
                observations = self._reset()
            actions = self.team.act(observations) if learn else self.team.predict(observations)
            next_obs, reward, terminations, truncations, _ = self.env.step(actions)
            if learn:
                self.team.observe(
                    observations, actions, reward, next_obs, terminations, truncations
                )
            rewards[t] = [reward.get(agent, 0.0) for agent in agents]
            observations = next_obs
            self.steps += 1
        self._observations = observations
        return rewards
