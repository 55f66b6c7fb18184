"""A learner that acts uniformly at random and learns nothing: the floor every learner must beat.

Actions are drawn from the learner's own generator (not from the action space's, so that a run
depends on the seed alone): uniform on ``[low, high]`` for a bounded ``Box``, uniform over the
values of a ``Discrete`` or ``MultiDiscrete`` space.
"""

from __future__ import annotations

from typing import Any

from gymnasium import spaces

from fuzzyrl.agents.base import Learner

__all__ = ["RandomLearner"]


class RandomLearner(Learner):
    """Uniform random actions; no learning, no parameters (a baseline)."""

    name = "random"

    def _setup(self) -> None:
        space = self.action_space
        if isinstance(space, spaces.Box) and not space.is_bounded():
            raise ValueError(f"a uniform policy needs a bounded Box action space, got {space}")
        if not isinstance(space, spaces.Box | spaces.Discrete | spaces.MultiDiscrete):
            raise ValueError(f"no uniform policy over a {type(space).__name__} action space")

    def act(self, obs: Any) -> Any:
        space = self.action_space
        if isinstance(space, spaces.Discrete):
            return int(space.start + self.rng.integers(space.n))
        if isinstance(space, spaces.MultiDiscrete):
            return (space.start + self.rng.integers(space.nvec)).astype(space.dtype)
        return self.rng.uniform(space.low, space.high).astype(space.dtype)

    def observe(self, *transition: Any) -> None:
        """Nothing to learn."""

    def predict(self, obs: Any, deterministic: bool = True) -> Any:
        return self.act(obs)
