"""A uniform discretiser: continuous observations → one integer state index for tabular learners.

Each dimension ``d`` of ``[low_d, high_d]`` is cut into ``bins_d`` equal cells; values outside the
interval fall into the first or last cell (so unbounded dimensions such as cart-pole velocities
need finite bounds chosen by the user). The cell indices are combined row-major (the last
dimension varies fastest) into one index in ``[0, Π bins_d)``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium import spaces

Array = np.ndarray

__all__ = ["UniformDiscretizer"]


class UniformDiscretizer:
    """Uniform grid over a box.

    Parameters
    ----------
    low, high
        Bounds of each dimension (finite, ``low < high``).
    bins
        Cells a dimension: one number for all dimensions or one per dimension.
    """

    def __init__(self, low: Sequence[float], high: Sequence[float], bins: int | Sequence[int]):
        self.low = np.asarray(low, dtype=float).ravel()
        self.high = np.asarray(high, dtype=float).ravel()
        if self.low.shape != self.high.shape:
            raise ValueError(f"low {self.low.shape} and high {self.high.shape} differ in shape")
        if not (np.isfinite(self.low).all() and np.isfinite(self.high).all()):
            raise ValueError("the discretiser needs finite bounds on every dimension")
        if not (self.low < self.high).all():
            raise ValueError("every low bound must be below its high bound")
        self.bins = np.broadcast_to(np.asarray(bins, dtype=np.intp), self.low.shape).copy()
        if (self.bins < 1).any():
            raise ValueError("every dimension needs at least one bin")
        self._strides = np.cumprod(np.r_[self.bins[1:], 1][::-1])[::-1]

    @classmethod
    def from_space(
        cls,
        space: spaces.Box,
        bins: int | Sequence[int],
        low: Sequence[float] | None = None,
        high: Sequence[float] | None = None,
    ) -> UniformDiscretizer:
        """A discretiser over a Box space; ``low``/``high`` override (e.g. infinite) bounds."""
        lo = space.low if low is None else low
        hi = space.high if high is None else high
        return cls(lo, hi, bins)

    @property
    def n_states(self) -> int:
        """Number of cells, ``Π bins_d``."""
        return int(np.prod(self.bins))

    def cells(self, obs: Array) -> Array:
        """Per-dimension cell indices, ``[..., n_dims]``."""
        x = np.asarray(obs, dtype=float)
        frac = (x - self.low) / (self.high - self.low)
        return np.clip(np.floor(frac * self.bins).astype(np.intp), 0, self.bins - 1)

    def __call__(self, obs: Array) -> Array:
        """The flat state index of each observation (``[...]`` for ``obs[..., n_dims]``)."""
        return self.cells(obs) @ self._strides
