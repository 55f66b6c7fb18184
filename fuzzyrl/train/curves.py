"""Learning-curve figures of a run folder (matplotlib, no display needed)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from fuzzyrl.io.atomic import atomic_write


def curve_stats(runs: Sequence[Sequence[float]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean, standard deviation and number of runs per episode index.

    Runs of different lengths (a seed that stopped early) count only where they have a value.
    """
    n = max((len(r) for r in runs), default=0)
    M = np.full((len(runs), n), np.nan)
    for i, r in enumerate(runs):
        M[i, : len(r)] = r
    count = (~np.isnan(M)).sum(axis=0)
    with np.errstate(invalid="ignore"):
        mean = np.nanmean(M, axis=0) if n else np.zeros(0)
        std = np.nanstd(M, axis=0) if n else np.zeros(0)
    return mean, std, count


def plot_learning_curve(
    runs: Sequence[Sequence[float]],
    path: str | Path,
    ylabel: str = "episode length (steps)",
    title: str = "",
    log_y: bool = True,
) -> Path:
    """Write a PNG of one curve per episode index: the mean over the runs, ± one std (shaded)
    when there are several; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mean, std, count = curve_stats(runs)
    x = np.arange(1, len(mean) + 1)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    label = f"mean of {len(runs)} seeds" if len(runs) > 1 else "seed"
    ax.plot(x, mean, marker="o", markersize=3, label=label)
    if len(runs) > 1:
        lo = np.maximum(mean - std, 1.0 if log_y else -np.inf)
        ax.fill_between(x, lo, mean + std, alpha=0.25, label="± 1 std")
    if log_y and len(mean) and np.nanmin(mean) > 0:
        ax.set_yscale("log")
    ax.set_xlabel("episode (trial)")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return atomic_write(path, buf.getvalue())
