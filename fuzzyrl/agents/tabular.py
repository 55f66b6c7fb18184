"""What the table-based learners share: observation → state index, the table's size, persistence.

The tabular learners (:mod:`~fuzzyrl.agents.tabular_q`, :mod:`~fuzzyrl.agents.td_prediction`,
:mod:`~fuzzyrl.agents.monte_carlo`, :mod:`~fuzzyrl.agents.fq_constraints`) have no rulebase; they
are :class:`~fuzzyrl.agents.base.Learner` s built from the env's spaces. States are the env's
``Discrete`` observations, or the cells of a :class:`~fuzzyrl.agents.discretize.UniformDiscretizer`
over a ``Box`` observation (``bins`` cells a dimension, between the space's bounds or the config's
``low``/``high`` where those are infinite).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from gymnasium import spaces

from fuzzyrl.agents.base import Learner, LearnerConfig
from fuzzyrl.agents.discretize import UniformDiscretizer

__all__ = ["TableConfig", "TableLearner"]


@dataclass
class TableConfig(LearnerConfig):
    """How a table learner maps observations to states."""

    #: cells a dimension of a ``Box`` observation (0: the observation is a ``Discrete`` index).
    bins: int = 0
    #: lower bounds of the cells of a ``Box`` observation (empty: the space's own).
    low: tuple[float, ...] = ()
    #: upper bounds of the cells (empty: the space's own).
    high: tuple[float, ...] = ()


class TableLearner(Learner):
    """Base of the table learners.

    Parameters
    ----------
    observation_space, action_space, seed, config
        As for every :class:`~fuzzyrl.agents.base.Learner` (the config a :class:`TableConfig`).
    discretizer
        Maps a continuous observation to a state index (default: from the config's ``bins``);
        ``None`` with ``bins`` 0: observations are indices of a ``Discrete`` space.
    """

    config_class = TableConfig

    def __init__(
        self,
        observation_space: Any,
        action_space: Any,
        seed: int = 0,
        config: TableConfig | None = None,
        discretizer: UniformDiscretizer | None = None,
    ) -> None:
        config = self._resolve_config(config)
        if discretizer is None and config.bins:
            if not isinstance(observation_space, spaces.Box):
                raise ValueError(f"bins: {config.bins} needs a Box observation space")
            discretizer = UniformDiscretizer.from_space(
                observation_space, config.bins, config.low or None, config.high or None
            )
        if discretizer is not None:
            self.n_states = discretizer.n_states
        elif isinstance(observation_space, spaces.Discrete):
            self.n_states = int(observation_space.n)
        else:
            raise ValueError(
                f"a table learner needs a Discrete observation space or bins (a discretiser), "
                f"got {observation_space}"
            )
        self.discretizer = discretizer
        self.n_actions = int(action_space.n) if isinstance(action_space, spaces.Discrete) else 0
        super().__init__(observation_space, action_space, seed=seed, config=config)

    def state(self, obs: Any) -> int:
        """The table row of an observation."""
        if self.discretizer is None:
            return int(obs)
        return int(self.discretizer(obs))
