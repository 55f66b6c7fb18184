"""A population of GARIC agents trained as one batched program (:mod:`fuzzyrl.agents.population`).

Every member tunes its own rulebase parameters, so the members' parameter vectors and AEN
weights are stacked into the rows of one :class:`~fuzzyrl.agents.garic.GARICRows`
(``params[B, n_params]``, ``aen_a[B, h, n]``, ``aen_b[B, n]``, ``aen_c[B, h]``): the equations a
single GARIC agent runs on its batch of one row run here on B rows, with every option of
:class:`~fuzzyrl.agents.garic.GARICConfig`, and one engine call a step,
``fis.gradient(X, params=P)``, gives every member's F and ∂F/∂p at its own state with its own
parameters. Each member draws its SAM perturbation from its own generator. Batched sums may round
differently in the last bit, so a member agrees with its single agent to ~1e-12, not bit for bit.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from fuzzyrl.agents.base import RulebaseLearner
from fuzzyrl.agents.garic import GARIC, GARICRows
from fuzzyrl.agents.population import MemberDraws, Population, Transition

Array = np.ndarray

__all__ = ["GARICPopulation"]


class GARICPopulation(Population[GARIC]):
    """``n_agents`` GARIC learners trained together (see the module docstring)."""

    member_class: ClassVar[type[RulebaseLearner]] = GARIC

    def begin(self) -> None:
        arrays = [(m.fis.params, m.aen_a, m.aen_b, m.aen_c) for m in self.members]
        stacked = [np.stack(a) for a in zip(*arrays, strict=True)]
        self.rows = GARICRows(self.fis, self.config, *stacked)
        space = self.members[0].action_space
        self._lo = np.asarray(space.low, dtype=np.float64).reshape(-1)
        self._hi = np.asarray(space.high, dtype=np.float64).reshape(-1)
        self._dtype = space.dtype
        self._draws = MemberDraws(self.rngs, [1] * self.n_agents)

    def finish(self) -> None:
        rows = self.rows
        for i, m in enumerate(self.members):
            m.fis.params[:] = rows.params[i]
            m.aen_a[...], m.aen_b[...], m.aen_c[...] = rows.aen_a[i], rows.aen_b[i], rows.aen_c[i]

    def start(self, rows: Array, X: Array) -> None:
        self.rows.start(rows)

    def act(self, X: Array) -> Array:
        step = self.rows.act(X, self._draws.standard_normal(self.n_agents))
        F = step.F_applied[:, None]
        return np.minimum(np.maximum(F, self._lo), self._hi).astype(self._dtype)

    def observe(self, t: Transition) -> None:
        self.rows.observe(t.failure, t.terminated, t.X_next)

    def end(self, rows: Array) -> None:
        self.rows.reset_trial(rows)

    def metrics(self, i: int) -> dict[str, float]:
        return self.rows.metrics(i)
