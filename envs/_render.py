"""A tiny numpy rasteriser for the ``rgb_array`` render mode of the fuzzyrl environments.

Every function draws in place on an ``(height, width, 3)`` ``uint8`` canvas whose origin is the
top-left pixel; shapes are given in pixel coordinates ``(column, row)`` as floats.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

Colour = tuple[int, int, int]
Canvas = npt.NDArray[np.uint8]


def blank(width: int, height: int, colour: Colour = (255, 255, 255)) -> Canvas:
    """Return a ``(height, width, 3)`` canvas filled with ``colour``."""
    canvas = np.empty((height, width, 3), dtype=np.uint8)
    canvas[:] = colour
    return canvas


def _pixel_grid(canvas: Canvas) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Column and row coordinates of the pixel centres of ``canvas``."""
    rows, cols = np.mgrid[0 : canvas.shape[0], 0 : canvas.shape[1]]
    return cols + 0.5, rows + 0.5


def fill_rect(canvas: Canvas, x0: float, y0: float, x1: float, y1: float, colour: Colour) -> None:
    """Fill the axis-aligned rectangle with corners ``(x0, y0)`` and ``(x1, y1)``."""
    h, w = canvas.shape[:2]
    c0, c1 = sorted((int(round(x0)), int(round(x1))))
    r0, r1 = sorted((int(round(y0)), int(round(y1))))
    canvas[max(r0, 0) : min(r1, h), max(c0, 0) : min(c1, w)] = colour


def fill_circle(canvas: Canvas, cx: float, cy: float, radius: float, colour: Colour) -> None:
    """Fill the disc of centre ``(cx, cy)`` and ``radius``."""
    cols, rows = _pixel_grid(canvas)
    canvas[(cols - cx) ** 2 + (rows - cy) ** 2 <= radius**2] = colour


def draw_segment(
    canvas: Canvas,
    start: tuple[float, float],
    end: tuple[float, float],
    width: float,
    colour: Colour,
) -> None:
    """Draw the segment from ``start`` to ``end`` as a band of total ``width`` pixels."""
    cols, rows = _pixel_grid(canvas)
    (ax, ay), (bx, by) = start, end
    dx, dy = bx - ax, by - ay
    length_sq = max(dx * dx + dy * dy, 1e-12)
    t = np.clip(((cols - ax) * dx + (rows - ay) * dy) / length_sq, 0.0, 1.0)
    dist_sq = (cols - ax - t * dx) ** 2 + (rows - ay - t * dy) ** 2
    canvas[dist_sq <= (width / 2) ** 2] = colour


def blend_wedge(
    canvas: Canvas,
    apex: tuple[float, float],
    heading: float,
    half_angle: float,
    radius: float,
    colour: Colour,
    alpha: float = 0.3,
) -> None:
    """Blend a circular sector (a camera's field of view) into ``canvas``.

    ``heading`` is the angle of the sector's axis in radians, measured from the +column axis towards
    the +row axis; the sector spans ``heading ± half_angle`` out to ``radius`` pixels.
    """
    cols, rows = _pixel_grid(canvas)
    dx, dy = cols - apex[0], rows - apex[1]
    offset = np.angle(np.exp(1j * (np.arctan2(dy, dx) - heading)))
    mask = (np.abs(offset) <= half_angle) & (dx * dx + dy * dy <= radius * radius)
    mixed = (1 - alpha) * canvas[mask] + alpha * np.asarray(colour, dtype=np.float64)
    canvas[mask] = mixed.astype(np.uint8)
