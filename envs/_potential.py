"""Potential fields ``Σ_j V_j / (1 + d_ij²)`` and the 9 moves shared by the multi-agent envs."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: Unit offsets of the 9 moves: 0 = stay, then counter-clockwise from east in 45° steps
#: (1 = E, 2 = NE, 3 = N, 4 = NW, 5 = W, 6 = SW, 7 = S, 8 = SE). Diagonals have length √2 here;
#: envs moving by a fixed distance normalise them.
MOVES: npt.NDArray[np.int64] = np.array(
    [(0, 0), (1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)], dtype=np.int64
)


def squared_distances(points: npt.ArrayLike, sources: npt.ArrayLike) -> FloatArray:
    """``d²[..., j]`` between every point ``points[..., :]`` and every source ``sources[j]``."""
    diff = np.asarray(points, dtype=np.float64)[..., None, :] - np.asarray(
        sources, dtype=np.float64
    )
    return np.einsum("...k,...k->...", diff, diff)


def potential(
    points: npt.ArrayLike,
    sources: npt.ArrayLike,
    values: npt.ArrayLike | None = None,
    mask: npt.ArrayLike | None = None,
) -> FloatArray:
    """Potential ``Σ_j V_j / (1 + d_j²)`` at each point, over the sources where ``mask`` holds.

    Parameters
    ----------
    points : array_like, shape (..., 2)
    sources : array_like, shape (S, 2)
    values : array_like, shape (S,), optional
        Source values V_j (default 1 for every source).
    mask : array_like of bool, broadcastable to (..., S), optional
        Which sources count for which point (default all).
    """
    terms = 1.0 / (1.0 + squared_distances(points, sources))
    if values is not None:
        terms = terms * np.asarray(values, dtype=np.float64)
    if mask is not None:
        terms = np.where(mask, terms, 0.0)
    return terms.sum(axis=-1)
