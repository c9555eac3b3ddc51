"""A matplotlib drawing of the arm in its walls (the fallback where no offscreen GL backend
renders the MuJoCo scene): the links as thick segments through the joint points from forward
kinematics, the ball tip, and the wall as points (the centres of the simulator's tiles)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import as_points
from tactile_opt.errors import InvalidInputError

__all__ = ["plot_arm_scene"]


def plot_arm_scene(
    joints: ArrayLike,
    wall: ArrayLike,
    labels: Sequence[str],
    path: str | Path,
    *,
    tip_radius: float = 0.005,
    title: str | None = None,
    azimuth: float = -90.0,
    elevation: float = 15.0,
) -> Path:
    """Draw the arm and the wall to ``path`` (PNG).

    Parameters
    ----------
    joints : (K, 3) array_like
        The arm's joint points in order from the base to the tip centre [m] (K >= 2).
    wall : (N, 3) array_like
        Points on the wall [m].
    labels : sequence of str
        Wall label of each point (N), for the colours and the legend.
    path : str or Path
        Output file.
    tip_radius : float
        Radius of the ball tip [m] (drawn to scale as a marker).
    azimuth, elevation : float
        matplotlib's 3-D view angles [deg].
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tactile_opt.plotting.scene import save_figure, set_metric_box

    pts = as_points(joints, "joints")
    if len(pts) < 2:
        raise InvalidInputError(f"joints needs at least 2 points, got {len(pts)}")
    w = np.asarray(wall, dtype=float).reshape(-1, 3)
    if len(labels) != len(w):
        raise InvalidInputError(f"labels has {len(labels)} entries for {len(w)} wall points")
    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    colours = ("#8c9fbf", "#cda873", "#8cbf8c")
    for i, lab in enumerate(dict.fromkeys(labels)):
        sel = np.array([x == lab for x in labels])
        ax.scatter(*w[sel].T, s=1.5, alpha=0.35, color=colours[i % len(colours)], label=lab)
    ax.plot(*pts.T, color="#d9482b", lw=5, solid_capstyle="round", label="arm links")
    ax.scatter(*pts[:-1].T, s=30, color="k", zorder=5)
    ax.scatter(*pts[-1], s=40, color="k", zorder=6,
               label=f"ball tip ({1e3 * tip_radius:g} mm)")  # fmt: skip
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    set_metric_box(ax, np.vstack([w, pts]) if len(w) else pts)
    ax.view_init(elev=elevation, azim=azimuth)
    ax.set_title(title or "The arm in the junction")
    ax.legend(loc="upper left", fontsize="small")
    return save_figure(fig, path)
