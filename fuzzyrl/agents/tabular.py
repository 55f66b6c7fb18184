"""What the table-based learners share: seeding, counters, observation → state index, ``learn``.

The tabular learners (:mod:`~fuzzyrl.agents.tabular_q`, :mod:`~fuzzyrl.agents.td_prediction`,
:mod:`~fuzzyrl.agents.monte_carlo`) have no rulebase, so they are not
:class:`~fuzzyrl.agents.base.RulebaseLearner` subclasses; they speak the same hooks of
:mod:`fuzzyrl.train.loop` (``on_episode_start``, ``act``, ``observe``, ``on_episode_end``,
``episode_metrics``) and carry the counters and seed it reads, so the one episode loop runs them
on any Gymnasium env. States are the env's ``Discrete`` observations, or the cells of a
:class:`~fuzzyrl.agents.discretize.UniformDiscretizer` for a ``Box`` observation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from fuzzyrl.agents.discretize import UniformDiscretizer

__all__ = ["TableLearner"]


class TableLearner:
    """Base of the table learners.

    Parameters
    ----------
    n_states
        Rows of the table (may be omitted with a discretiser: its number of cells).
    seed
        Seeds :attr:`rng`, the learner's only random source (and the loop's resets).
    discretizer
        Maps a continuous observation to a state index; ``None``: observations are indices.
    """

    def __init__(
        self,
        n_states: int | None,
        seed: int = 0,
        discretizer: UniformDiscretizer | None = None,
    ) -> None:
        if n_states is None:
            if discretizer is None:
                raise ValueError("give n_states or a discretizer")
            n_states = discretizer.n_states
        self.n_states = int(n_states)
        self.discretizer = discretizer
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.num_timesteps = 0
        self.num_episodes = 0

    def state(self, obs: Any) -> int:
        """The table row of an observation."""
        if self.discretizer is None:
            return int(obs)
        return int(self.discretizer(obs))

    def on_episode_start(self, obs: Any, info: dict[str, Any]) -> None:
        """A trial begins (nothing to do by default)."""

    def on_episode_end(self, terminated: bool, truncated: bool, info: dict[str, Any]) -> None:
        """The trial ended (nothing to do by default)."""

    def episode_metrics(self) -> dict[str, float]:
        """Per-episode values the loop records (none)."""
        return {}

    def learn(
        self,
        env: Any,
        total_steps: int | None = None,
        total_episodes: int | None = None,
        progress_bar: bool = False,
        callback: Callable[..., Any] | list[Callable[..., Any]] | None = None,
    ) -> list:
        """Run :func:`fuzzyrl.train.loop.run` on ``env``; returns its episode records."""
        from fuzzyrl.train.loop import run

        return run(self, env, total_steps, total_episodes, progress_bar, callback)
