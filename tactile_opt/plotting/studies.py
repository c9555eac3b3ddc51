"""Study figures: grouped bars with error bars, rate and mean curves with confidence bands.

The functions take plain numbers (computed from the results store by
:mod:`tactile_opt.studies.report`) and write one PNG each.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tactile_opt.plotting.scene import save_figure

__all__ = ["plot_grouped_bars", "plot_mean_band", "plot_rate_band"]


def _figure(size: tuple[float, float]):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt, *plt.subplots(figsize=size)


def _finish(plt, fig, ax, path: str | Path, *, title: str, grid_axis: str = "both") -> Path:
    """Title, grid and legend, then write ``path`` (PNG, 150 dpi) and close the figure."""
    if title:
        ax.set_title(title)
    ax.grid(axis=grid_axis, alpha=0.3)
    ax.legend(frameon=False, fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path, dpi=150, tight=False)


def plot_grouped_bars(
    groups: Sequence[str],
    series: Sequence[str],
    means: np.ndarray,
    sds: np.ndarray,
    path: str | Path,
    *,
    ylabel: str,
    title: str = "",
) -> Path:
    """Bars of ``means`` (G groups × S series) with ±``sds`` error bars (Figure 5 style)."""
    plt, fig, ax = _figure((6.4, 3.8))
    m = np.asarray(means, dtype=float).reshape(len(groups), len(series))
    s = np.asarray(sds, dtype=float).reshape(m.shape)
    width = 0.8 / max(1, len(series))
    x = np.arange(len(groups))
    for j, name in enumerate(series):
        ax.bar(x + (j - (len(series) - 1) / 2) * width, m[:, j], width, yerr=s[:, j],
               capsize=3, label=name)  # fmt: skip
    ax.set_xticks(x, list(groups))
    ax.set_ylabel(ylabel)
    return _finish(plt, fig, ax, path, title=title, grid_axis="y")


def plot_rate_band(
    x: Sequence[float],
    rate: Sequence[float],
    lo: Sequence[float],
    hi: Sequence[float],
    path: str | Path,
    *,
    xlabel: str,
    ylabel: str,
    title: str = "",
    reference: dict[float, float] | None = None,
) -> Path:
    """A rate curve with its confidence band (e.g. Wilson 95 %), and optional reference marks
    (the paper's values)."""
    plt, fig, ax = _figure((5.4, 3.6))
    ax.fill_between(x, lo, hi, alpha=0.25, label="95 % Wilson interval")
    ax.plot(x, rate, "o-", label="ours")
    if reference:
        ax.plot(list(reference), list(reference.values()), "k*", ms=10, label="paper")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return _finish(plt, fig, ax, path, title=title)


def plot_mean_band(
    x: Sequence[float],
    mean: Sequence[float],
    sd: Sequence[float],
    path: str | Path,
    *,
    xlabel: str,
    ylabel: str,
    title: str = "",
    reference: dict[float, float] | None = None,
) -> Path:
    """A mean curve with a ±1 sd band, and optional reference marks (the paper's values)."""
    plt, fig, ax = _figure((5.4, 3.6))
    m, s = np.asarray(mean, dtype=float), np.asarray(sd, dtype=float)
    ax.fill_between(x, m - s, m + s, alpha=0.25, label="± 1 sd")
    ax.plot(x, m, "o-", label="ours (mean)")
    if reference:
        ax.plot(list(reference), list(reference.values()), "k*", ms=10, label="paper")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return _finish(plt, fig, ax, path, title=title)
