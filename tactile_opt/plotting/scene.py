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

__all__ = ["plot_probe_run", "wall_points"]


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
    walls = wall_points(env, rng, n=6000)
    for i, lab in enumerate(labels):
        pts = walls[lab]
        if len(pts):
            ax.scatter(*pts.T, s=0.3, alpha=0.15, color=colours[i % len(colours)])
    if results:
        trail = np.vstack([r.path for r in results])
        ax.plot(*trail.T, color="0.3", lw=0.7, label="tip path")
    for i, lab in enumerate(labels):
        pts = np.array([r.touch.point for r in results if r.touch and r.touch.label == lab])
        if len(pts):
            ax.scatter(*pts.T, s=18, color=colours[i % len(colours)], edgecolor="k",
                       label=f"touches on {lab}")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    everything = np.vstack([*(w for w in walls.values() if len(w)), env.start[None, :]])
    mid = 0.5 * (everything.min(0) + everything.max(0))
    half = 0.5 * float(np.max(everything.max(0) - everything.min(0)))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_title(title or f"{env.name}: {sum(r.contact for r in results)} touches")
    ax.legend(loc="upper left", fontsize="small")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return out
