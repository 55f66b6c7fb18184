"""Minimax-Q: Q-learning for two-player zero-sum stochastic games.

Source: M. L. Littman, "Markov games as a framework for multi-agent reinforcement learning",
ICML 1994, §4 (the algorithm, Figure 1); the MARL tutorial (seed ``003``), "Fully competitive
tasks". Each player i keeps ``Q_i(x, u_i, o)`` over its own action u_i and the opponent's o, a
mixed policy ``h_i(x, ·)`` and a value ``V_i(x)``; after the transition ``(x, u_i, o, r_i, x')``::

    Q_i(x, u_i, o) ← (1 − α) Q_i(x, u_i, o) + α [r_i + γ V_i(x')]
    h_i(x, ·) ← arg max_h min_o Σ_u h(u) Q_i(x, u, o)
    V_i(x)    ← min_o Σ_u h_i(x, u) Q_i(x, u, o)          (m_1(Q, x) of the tutorial)
    α ← α · learning_rate_decay

The maximin of the stage game ``Q_i(x, ·, ·)`` is a linear program (:func:`maximin`, solved by
``scipy.optimize.linprog``'s HiGHS): maximise v over (h, v) subject to
``Σ_u h(u) Q(u, o) ≥ v`` for every o, ``Σ_u h(u) = 1``, ``h ≥ 0``.

Acting (Littman's): with probability ε a uniformly random action, otherwise one drawn from
``h_i(x, ·)``. :meth:`MinimaxQ.predict` draws from ``h_i`` without the ε (a mixed equilibrium
cannot be played deterministically; ``deterministic=True`` means "no exploration" here — ours).

Defaults from Littman's soccer runs: ``Q = 1``, ``V = 1``, ``h`` uniform at the start, α = 1
decayed by 0.9999954 a step (α falls to 0.01 over 10⁶ steps), ε = 0.2 ("explor"), γ = 0.9.

Choices the paper leaves open (ours): the learner plays both players of a two-player game (each
its own Q, h, V from its own reward; a learner a player is Littman's "trained against itself");
a terminated transition bootstraps nothing; when the LP fails (it does not for a finite table)
the error is raised, not hidden.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import linprog

from fuzzyrl.agents.exploration import sample
from fuzzyrl.agents.stochastic_game import GameConfig, GameLearner

Array = np.ndarray

__all__ = ["MinimaxQ", "MinimaxQConfig", "maximin"]


def maximin(Q: Array) -> tuple[Array, float]:
    """The maximin mixed policy and value of the zero-sum stage game ``Q[u, o]`` (the row player
    maximises): ``h = arg max_h min_o Σ_u h(u) Q(u, o)`` and that value.

    One ``scipy.optimize.linprog`` (HiGHS) over ``(h_1 … h_A, v)``: minimise −v subject to
    ``v − Σ_u h(u) Q(u, o) ≤ 0`` for every o, ``Σ h = 1``, ``0 ≤ h ≤ 1``, v free.
    """
    Q = np.asarray(Q, dtype=np.float64)
    n_u, n_o = Q.shape
    c = np.zeros(n_u + 1)
    c[-1] = -1.0
    A_ub = np.hstack([-Q.T, np.ones((n_o, 1))])
    A_eq = np.ones((1, n_u + 1))
    A_eq[0, -1] = 0.0
    bounds = [(0.0, 1.0)] * n_u + [(None, None)]
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(n_o), A_eq=A_eq, b_eq=[1.0], bounds=bounds)
    if res.status != 0:
        raise RuntimeError(f"the stage game's LP failed: {res.message}")
    h = np.clip(res.x[:n_u], 0.0, None)
    return h / h.sum(), float(res.x[-1])


@dataclass
class MinimaxQConfig(GameConfig):
    """Hyper-parameters of minimax-Q (defaults: Littman 1994's soccer runs)."""

    #: discount γ (Littman: 0.9).
    discount: float = 0.9
    #: the initial learning rate α (Littman: 1.0).
    learning_rate: float = 1.0
    #: factor applied to α after every update (Littman: 0.9999954, α → 0.01 in 10⁶ steps).
    learning_rate_decay: float = 0.9999954
    #: probability ε of a uniformly random action (Littman's "explor": 0.2).
    epsilon: float = 0.2
    #: initial Q(x, u, o) and V(x) (Littman: 1).
    q_init: float = 1.0


class MinimaxQ(GameLearner):
    """Minimax-Q for both players of a two-player zero-sum game (module docstring)."""

    name = "minimax_q"
    config_class = MinimaxQConfig
    config: MinimaxQConfig

    def _setup(self) -> None:
        super()._setup()
        if len(self.agents) != 2:
            raise ValueError(f"minimax-Q plays two-player games, got {len(self.agents)} players")
        self._require_epsilon_greedy("it draws from its mixed policy otherwise (Littman)")
        q0 = float(self.config.q_init)
        n0, n1 = self.n_actions
        shapes = {self.agents[0]: (n0, n1), self.agents[1]: (n1, n0)}
        #: ``Q[agent][x, own action, opponent's action]``
        self.Q = {a: np.full((self.n_states, *shape), q0) for a, shape in shapes.items()}
        #: ``policy[agent][x, own action]``: the maximin mixed policy
        self.policy = {a: np.full((self.n_states, s[0]), 1.0 / s[0]) for a, s in shapes.items()}
        #: ``V[agent][x]``
        self.V = {a: np.full(self.n_states, q0) for a in self.agents}
        self.alpha = float(self.config.learning_rate)

    def policy_action(self, i: int, x: int) -> int:
        """A draw from the maximin policy ``h_i(x, ·)``."""
        return int(sample(self.policy[self.agents[i]][x], self.rng))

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
        x, x2 = self.state(obs), self.state(next_obs)
        u = self.joint(action)
        for i, agent in enumerate(self.agents):
            own, other = u[i], u[1 - i]
            target = float(reward[agent]) + self.bootstrap(terminated, agent) * self.V[agent][x2]
            Q = self.Q[agent]
            Q[x, own, other] += self.alpha * (target - Q[x, own, other])
            self.policy[agent][x], self.V[agent][x] = maximin(Q[x])
        self.alpha *= self.config.learning_rate_decay

    def tables(self) -> dict[str, dict[str, Array]]:
        return {"Q": self.Q, "policy": self.policy, "V": self.V}

    def _scalars(self) -> dict[str, Any]:
        return {**super()._scalars(), "learning_rate": self.alpha}

    def _set_scalars(self, scalars: Any) -> None:
        super()._set_scalars(scalars)
        self.alpha = float(scalars["learning_rate"])
