"""Berenji's FQ-learning: Q-learning whose goals and constraints are fuzzy.

Source: H. R. Berenji, "Fuzzy Q-learning: a new approach for fuzzy dynamic programming", Proc.
FUZZ-IEEE 1994 (after Bellman & Zadeh's fuzzy dynamic programming, 1970); H. R. Berenji's
tutorial "Fuzzy reinforcement learning", FUZZ-IEEE 2007.

The value of doing ``a`` in ``x`` is the *confluence* (∧ = min) of the reinforcement with the
fuzzy constraint ``μ_C(x, a)`` on performing ``a`` in ``x``::

    FQ(x, a) = E{(r + γ V(y)) ∧ μ_C(x, a)},    V(x) = max_a FQ(x, a)

learned from each transition ``(x, a, r, y)`` by

    FQ(x, a) ← FQ(x, a) + β [(r + γ V(y)) ∧ μ_C(x, a) − FQ(x, a)]

(``V(y) = 0`` when the episode terminated in ``y``, bootstrapped when it was truncated). The
action is the one with the highest FQ, ties broken at random ("if multiple exist, select randomly
among them"), plus ε-greedy or Boltzmann exploration while learning. The goal enters as the
reinforcement: a reward in [0, 1] that is the goal's membership (e.g. "in the vicinity of door k"
in :mod:`envs.fuzzy_navigation`), so FQ values are degrees of satisfaction in [0, 1]: along a path
the minimum of the discounted goal and of every constraint met on the way (Bellman–Zadeh's
decision as the confluence of goals and constraints). An action with ``μ_C(x, a) = 0`` (a hard
constraint) has FQ = 0 forever and is never the greedy choice once any other action has value.

The constraint is read, for the state the learner is in, from ``constraint(obs, info)`` (an
``[n_actions]`` vector; by default ``info["constraint"]`` as :mod:`envs.fuzzy_navigation` gives
it on reset and on every step). ``use_constraint=False`` makes ``μ_C ≡ 1``: the same learner
without the constraint, i.e. plain Q-learning on the goal reward (clipped at 1).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.agents.exploration import ExplorationConfig, greedy
from fuzzyrl.agents.tabular import TableConfig, TableLearner

Array = np.ndarray

#: ``constraint(obs, info) -> μ_C(x, ·)`` of every action in the state of ``obs``.
Constraint = Callable[[Any, dict[str, Any]], Array]

__all__ = ["Constraint", "FQConstraints", "FQConstraintsConfig", "info_constraint"]


def info_constraint(obs: Any, info: dict[str, Any]) -> Array:
    """``info["constraint"]``: the env's memberships ``μ_C(x, a)`` of the current state."""
    return np.asarray(info["constraint"], dtype=float)


@dataclass
class FQConstraintsConfig(ExplorationConfig, TableConfig):
    """Hyper-parameters of FQ-learning (Berenji 1994 gives none for this task: all ours)."""

    #: discount γ.
    discount: float = 0.9
    #: learning rate β.
    learning_rate: float = 0.5
    #: apply the fuzzy constraint (False: μ_C ≡ 1, the unconstrained learner).
    use_constraint: bool = True


class FQConstraints(TableLearner):
    """FQ-learning over a table ``FQ[n_states, n_actions]`` (initially 0).

    Parameters
    ----------
    observation_space, action_space, seed, config, discretizer
        As for every :class:`~fuzzyrl.agents.tabular.TableLearner` (config:
        :class:`FQConstraintsConfig`; a ``Discrete`` action space).
    constraint
        Where ``μ_C(x, ·)`` comes from (default :func:`info_constraint`).
    """

    config_class = FQConstraintsConfig

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        seed: int = 0,
        config: FQConstraintsConfig | None = None,
        constraint: Constraint = info_constraint,
        discretizer: Any = None,
    ) -> None:
        self.constraint = constraint
        super().__init__(observation_space, action_space, seed, config, discretizer)

    def _setup(self) -> None:
        self.FQ = np.zeros((self.n_states, self.n_actions))
        self.explorer = self.config.explorer()
        self._mu = np.ones(self.n_actions)  # μ_C(x, ·) of the state the learner is in

    def _membership(self, obs: Any, info: dict[str, Any]) -> Array:
        if not self.config.use_constraint:
            return np.ones(self.n_actions)
        return self.constraint(obs, info)

    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        self._mu = self._membership(obs, info)

    def act(self, obs: Any) -> int:
        return int(self.explorer.select(self.FQ[self.state(obs)], self.rng))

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
        c = self.config
        x, y, a = self.state(obs), self.state(next_obs), int(action)
        v_next = 0.0 if terminated else float(self.FQ[y].max())
        target = min(float(reward) + c.discount * v_next, float(self._mu[a]))
        self.FQ[x, a] += c.learning_rate * (target - self.FQ[x, a])
        self._mu = self._membership(next_obs, info)

    def on_episode_end(self, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
        self.explorer.end_episode()

    def predict(self, obs: Any, deterministic: bool = True) -> int:
        """The action of highest FQ (random tie-break), or an exploring one if not deterministic."""
        q = self.FQ[self.state(obs)]
        if deterministic:
            return int(greedy(q, self.rng))
        return int(self.explorer.select(q, self.rng))
