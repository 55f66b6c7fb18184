"""First-visit Monte Carlo prediction of V^π and Q^π.

Source: Sutton & Barto (1998), *Reinforcement Learning: An Introduction*, §5.1 (first-visit MC
prediction) and §5.2 (action values); the MARL tutorial's Monte Carlo slide (seed ``003``). At the
end of each episode ``s_0, a_0, r_1, s_1, …, r_T`` the returns

    G_t = r_{t+1} + γ G_{t+1},   G_T = 0

are computed backwards, and for the *first* visit of each state ``s`` (each pair ``(s, a)``) in
the episode ``G_t`` is added to its list of returns; ``V(s)`` (``Q(s, a)``) is the mean of its
returns (kept as running sums and counts). An episode that was truncated contributes its
truncated returns (Monte Carlo cannot bootstrap): evaluate policies whose episodes terminate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.agents.tabular import TableConfig
from fuzzyrl.agents.td_prediction import PolicyEvaluator

Array = np.ndarray

__all__ = ["FirstVisitMC", "MCConfig", "first_visit_returns"]


def first_visit_returns(
    states: list[int], rewards: list[float], gamma: float
) -> tuple[Array, Array]:
    """Indices ``t`` of first visits in ``states`` and the returns ``G_t`` there.

    ``states[t]`` is the state (or pair index) at step ``t`` and ``rewards[t]`` the reward
    ``r_{t+1}`` that followed it.
    """
    T = len(states)
    G = np.empty(T)
    g = 0.0
    for t in range(T - 1, -1, -1):
        g = rewards[t] + gamma * g
        G[t] = g
    _, first = np.unique(np.asarray(states, dtype=np.intp), return_index=True)
    return first, G[first]


@dataclass
class MCConfig(TableConfig):
    """Hyper-parameters of first-visit Monte Carlo prediction."""

    #: discount factor γ of the returns.
    discount: float = 0.9


class FirstVisitMC(PolicyEvaluator):
    """First-visit MC estimates :attr:`V` ``[S]`` and :attr:`Q` ``[S, A]`` of ``policy``
    (config: :class:`MCConfig`; a ``Discrete`` action space).

    ``V`` and ``Q`` are NaN where no return has been seen yet.
    """

    config_class = MCConfig

    def _setup(self) -> None:
        self.v_sum = np.zeros(self.n_states)
        self.v_count = np.zeros(self.n_states, dtype=np.int64)
        self.q_sum = np.zeros((self.n_states, self.n_actions))
        self.q_count = np.zeros((self.n_states, self.n_actions), dtype=np.int64)
        self._states: list[int] = []
        self._pairs: list[int] = []
        self._rewards: list[float] = []

    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self._states, self._pairs, self._rewards = [], [], []

    def observe(
        self,
        obs: Any,
        action: Any,
        reward: float,
        next_obs: Any,
        terminated: bool,
        truncated: bool,
        info: dict[str, Any],
    ) -> None:
        s = self.state(obs)
        self._states.append(s)
        self._pairs.append(s * self.n_actions + int(action))
        self._rewards.append(float(reward))

    def on_episode_end(self, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
        if not self._states:
            return
        t, G = first_visit_returns(self._states, self._rewards, self.config.discount)
        s = np.asarray(self._states)[t]
        np.add.at(self.v_sum, s, G)
        np.add.at(self.v_count, s, 1)
        t, G = first_visit_returns(self._pairs, self._rewards, self.config.discount)
        p = np.asarray(self._pairs)[t]
        np.add.at(self.q_sum.reshape(-1), p, G)
        np.add.at(self.q_count.reshape(-1), p, 1)

    @property
    def V(self) -> Array:
        with np.errstate(invalid="ignore"):
            return self.v_sum / self.v_count

    @property
    def Q(self) -> Array:
        with np.errstate(invalid="ignore"):
            return self.q_sum / self.q_count
