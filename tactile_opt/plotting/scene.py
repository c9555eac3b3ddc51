"""3-D pictures of an environment, touches and tip paths (matplotlib, imported lazily)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tactile_opt._validation import FloatArray

if TYPE_CHECKING:
    from tactile_opt.environments import Environment
    from tactile_opt.probing import ProbeResult

__all__ = ["plot_probe_run", "save_figure", "set_metric_box", "wall_points"]


def save_figure(fig, path: str | Path, *, dpi: int = 130, tight: bool = True) -> Path:
    """Write ``fig`` to ``path`` atomically (folders created; format from the suffix, PNG by
    default; tight bounding box unless ``tight=False``), close it and return the path."""
    import matplotlib.pyplot as plt

    from tactile_opt._io import atomic_path

    out = Path(path)
    try:
        with atomic_path(out) as tmp:
            fig.savefig(tmp, dpi=dpi, format=out.suffix[1:] or "png",
                        **({"bbox_inches": "tight"} if tight else {}))  # fmt: skip
    finally:
        plt.close(fig)
    return out


def set_metric_box(
    ax, points: FloatArray, *, max_ratio: float = 4.0, max_ticks: int = 6
) -> None:
    """Fit 3-D axes to ``points`` with one scale on every axis, except that no box side is
    drawn shorter than ``1 / max_ratio`` of the longest (long narrow bores stay readable); the
    longest side gets at most ``max_ticks`` ticks, the others proportionally fewer (at least 2)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = np.maximum(hi - lo, 1e-6)
    mid = 0.5 * (lo + hi)
    shown = np.maximum(span, span.max() / max_ratio) * 1.05
    ax.set_xlim(mid[0] - shown[0] / 2, mid[0] + shown[0] / 2)
    ax.set_ylim(mid[1] - shown[1] / 2, mid[1] + shown[1] / 2)
    ax.set_zlim(mid[2] - shown[2] / 2, mid[2] + shown[2] / 2)
    ax.set_box_aspect(tuple(shown))
    from matplotlib.ticker import MaxNLocator

    for axis, side in zip((ax.xaxis, ax.yaxis, ax.zaxis), shown, strict=True):
        n = max(2, round(max_ticks * side / shown.max()))
        axis.set_major_locator(MaxNLocator(n + 1, steps=[1, 2, 2.5, 5, 10]))


def wall_points(
    env: Environment,
    rng: np.random.Generator,
    *,
    n: int = 20000,
    bounds: tuple[FloatArray, FloatArray] | None = None,
    tol: float = 1e-7,
) -> dict[str, FloatArray]:
    """Points on the wall of ``env``, by label, for drawing.

    Random points in ``bounds`` (default: the workspace's bounding box) are projected onto each
    wall primitive and kept where they lie on the boundary of the free space.

    Returns
    -------
    dict of str to (M, 3) ndarray
    """
    if bounds is None:
        ws = env.workspace
        lo = np.minimum(ws.shoulder, ws.shoulder_end) - ws.outer_radius
        hi = np.maximum(ws.shoulder, ws.shoulder_end) + ws.outer_radius
    else:
        lo, hi = (np.asarray(b, dtype=float) for b in bounds)
    out: dict[str, FloatArray] = {}
    for spec in env.walls:
        raw = rng.uniform(lo, hi, size=(n, 3))
        on = spec.primitive.project(raw)
        inside_box = np.all((on >= lo) & (on <= hi), axis=1)
        on = on[inside_box]
        keep = np.abs(env.signed_distance(on)) < tol
        on = on[keep]
        out[spec.label] = on[env.workspace.contains(on)] if len(on) else on
    return out


def plot_probe_run(
    env: Environment,
    results: Sequence[ProbeResult],
    path: str | Path,
    *,
    title: str | None = None,
    seed: int = 0,
) -> Path:
    """Draw the walls, the tip path and the touches of a sequence of probe motions to ``path``.

    Touches are coloured by the wall they landed on (ground truth labels).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(seed)
    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    labels = [s.label for s in env.walls]
    walls = wall_points(env, rng, n=20000)
    for i, lab in enumerate(labels):
        pts = walls[lab]
        if len(pts):
            ax.scatter(*pts.T, s=0.4, alpha=0.12, color=colours[i % len(colours)])
    if results:
        trail = np.vstack([r.path for r in results])
        ax.plot(*trail.T, color="0.3", lw=0.7, label="tip path")
    for i, lab in enumerate(labels):
        pts = np.array([r.touch.point for r in results if r.touch and r.touch.label == lab])
        if len(pts):
            ax.scatter(
                *pts.T,
                s=18,
                color=colours[i % len(colours)],
                edgecolor="k",
                label=f"touches on {lab}",
            )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    everything = np.vstack([*(w for w in walls.values() if len(w)), env.start[None, :]])
    if results:
        everything = np.vstack([everything, trail])
    set_metric_box(ax, everything)
    ax.set_title(title or f"{env.name}: {sum(r.contact for r in results)} touches")
    ax.legend(loc="upper left", fontsize="small")
    return save_figure(fig, path)
