"""Independent learners: every player a single-agent Q-learner that ignores the others.

Source: the MARL tutorial (seed ``003``), "Single-agent learning: ignore other agents";
Claus & Boutilier (1998), §3 (independent learners, ILs). Player i learns ``Q_i(x, u_i)`` over
its own actions from its own reward, as if the others were part of a stationary environment
(which they are not: they learn too — "convergence not guaranteed")::

    Q_i(x, u_i) ← Q_i(x, u_i) + α [r_i + γ max_a Q_i(x', a) − Q_i(x, u_i)]

Each player is one :class:`~fuzzyrl.agents.tabular_q.QLearning` (or, by
:attr:`IndependentQConfig.learner`, one SARSA or Q(λ) learner: the update equations are
theirs, :mod:`fuzzyrl.agents.tabular_q`), built from its own spaces and this config; all of
them draw from this learner's one generator (ours: one random source, saved once).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from fuzzyrl.agents.base import Learner
from fuzzyrl.agents.tabular_q import QLambda, QLearning, Sarsa, TabularConfig, TabularLearner

__all__ = ["LEARNERS", "IndependentQ", "IndependentQConfig"]

#: the single-agent learners a player can be.
LEARNERS: dict[str, type[TabularLearner]] = {
    "q_learning": QLearning,
    "sarsa": Sarsa,
    "q_lambda": QLambda,
}


@dataclass
class IndependentQConfig(TabularConfig):
    """Hyper-parameters of every player (:class:`~fuzzyrl.agents.tabular_q.TabularConfig`) and
    the learner each player is."""

    #: ``"q_learning"``, ``"sarsa"`` or ``"q_lambda"``.
    learner: str = "q_learning"


class IndependentQ(Learner):
    """Independent single-agent learners, one a player of a PettingZoo env (module docstring).

    Parameters: the dicts of every player's spaces, a seed, an :class:`IndependentQConfig`.
    """

    name = "independent_q"
    multi_agent = True
    config_class = IndependentQConfig
    config: IndependentQConfig

    def _setup(self) -> None:
        if self.config.learner not in LEARNERS:
            raise ValueError(
                f"unknown learner '{self.config.learner}': one of {', '.join(LEARNERS)}"
            )
        cls = LEARNERS[self.config.learner]
        #: the players' learners, by agent name
        self.players = {
            agent: cls(self.observation_space[agent], space, seed=self.seed, config=self.config)
            for agent, space in self.action_space.items()
        }
        for player in self.players.values():
            player.rng = self.rng

    def on_episode_start(self, obs: dict[str, Any], info: dict[str, Any]) -> None:
        for agent, player in self.players.items():
            player.on_episode_start(obs[agent], info.get(agent, {}))

    def act(self, obs: dict[str, Any]) -> dict[str, int]:
        return {agent: player.act(obs[agent]) for agent, player in self.players.items()}

    def predict(self, obs: dict[str, Any], deterministic: bool = True) -> dict[str, int]:
        return {
            agent: player.predict(obs[agent], deterministic)
            for agent, player in self.players.items()
        }

    def observe(
        self,
        obs: dict[str, Any],
        action: dict[str, Any],
        reward: dict[str, float],
        next_obs: dict[str, Any],
        terminated: dict[str, bool],
        truncated: dict[str, bool],
        info: dict[str, Any],
    ) -> None:
        for agent, player in self.players.items():
            player.observe(
                obs[agent],
                action[agent],
                reward[agent],
                next_obs[agent],
                terminated[agent],
                truncated[agent],
                info.get(agent, {}),
            )

    def on_episode_end(self, terminated: Any, truncated: Any, info: dict[str, Any]) -> None:
        for agent, player in self.players.items():
            player.on_episode_end(terminated[agent], truncated[agent], info.get(agent, {}))

    def _arrays(self) -> dict[str, Any]:
        return {
            f"{key}_{agent}": value
            for agent, player in self.players.items()
            for key, value in player._arrays().items()
        }

    def _set_arrays(self, arrays: Any) -> None:
        for agent, player in self.players.items():
            player._set_arrays({key: arrays[f"{key}_{agent}"] for key in player._arrays()})

    def _scalars(self) -> dict[str, Any]:
        return {agent: player._scalars() for agent, player in self.players.items()}

    def _set_scalars(self, scalars: Any) -> None:
        for agent, player in self.players.items():
            player._set_scalars(scalars[agent])
