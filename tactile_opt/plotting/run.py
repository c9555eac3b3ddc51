"""Figure 8 of the paper, for any run: touches, tip path, fitted primitives, intersections."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry import Primitive
from tactile_opt.kinds import kind_of
from tactile_opt.plotting.scene import save_figure, set_metric_box, wall_points

if TYPE_CHECKING:
    from tactile_opt.environments import Environment
    from tactile_opt.exploration import RunRecord

__all__ = ["draw_run", "plot_runs", "surface_mesh"]


def surface_mesh(
    primitive: Primitive, support: FloatArray, *, margin: float = 0.02, n: int = 24
) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    """A parametric mesh (X, Y, Z) of ``primitive`` over the region its ``support`` points span
    (plus ``margin`` [m]): the kind's :meth:`~tactile_opt.kinds.PrimitiveKind.mesh`; None if
    there is nothing to draw."""
    s = np.asarray(support, dtype=float).reshape(-1, 3)
    return kind_of(primitive).mesh(primitive, s, margin, n)


def draw_run(
    ax,
    env: Environment,
    record: RunRecord,
    *,
    seed: int = 0,
    show_walls: bool = True,
    curves: bool = True,
) -> None:
    """Draw one run on 3-D axes: light true walls, the tip path, touches coloured by mapped
    primitive, wire meshes of the fitted primitives and their intersection curves."""
    import matplotlib.pyplot as plt

    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    everything = [record.touch_points, record.path]
    if show_walls:
        walls = wall_points(env, np.random.default_rng(seed), n=8000)
        for pts in walls.values():
            if len(pts):
                ax.scatter(*pts.T, s=0.3, alpha=0.06, color="0.5")
    ax.plot(*record.path.T, color="0.35", lw=0.6, label=f"tip path ({record.path_length:.2f} m)")
    assigned = np.zeros(record.n_touches, dtype=bool)
    fitted = []
    for k, summ in enumerate(record.primitives):
        col = colours[k % len(colours)]
        idx = np.asarray(summ.point_indices, dtype=int)
        assigned[idx] = True
        prim = summ.primitive()
        fitted.append(prim)
        dims = ", ".join(
            f"{name[0]} {val * 100:.2f} cm"
            if "angle" not in name
            else f"{name} {np.degrees(val):.1f}°"
            for name, val in summ.dimensions.items()
        )
        if len(idx):
            ax.scatter(
                *record.touch_points[idx].T,
                s=16,
                color=col,
                edgecolor="k",
                lw=0.4,
                label=f"{summ.kind} #{summ.id} ({len(idx)} pts" + (f", {dims})" if dims else ")"),
            )
        mesh = surface_mesh(prim, record.touch_points[idx])
        if mesh is not None:
            ax.plot_wireframe(*mesh, color=col, lw=0.35, alpha=0.5)
    if (~assigned).any():
        ax.scatter(
            *record.touch_points[~assigned].T, s=14, color="w", edgecolor="k", label="unexplained"
        )
    if curves and len(fitted) > 1:
        from tactile_opt.fitting import intersection_curves

        for i in range(len(fitted)):
            for j in range(i + 1, len(fitted)):
                try:
                    cs = intersection_curves(fitted[i], fitted[j], n=256)
                except Exception:
                    continue
                for c in cs if isinstance(cs, list | tuple) else [cs]:
                    c = np.asarray(c)
                    if c.ndim == 2 and len(c):
                        keep = env.workspace.contains(c)
                        if keep.any():
                            ax.plot(*c[keep].T, color="k", lw=1.4)
    pts = np.vstack([e for e in everything if len(e)])
    set_metric_box(ax, pts)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    verdict = "identified" if record.identified else record.stop_reason
    ax.set_title(
        f"{record.strategy.get('name')}: {record.n_touches} touches, "
        f"{record.path_length:.2f} m, {verdict}",
        fontsize="medium",
    )
    ax.legend(loc="upper left", fontsize="x-small")


def plot_runs(
    env: Environment, records: Sequence[RunRecord], path: str | Path, *, seed: int = 0
) -> Path:
    """Runs side by side (the paper's Figure 8 shows USD and Best Cone), written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.5 * len(records), 7))
    for k, rec in enumerate(records):
        ax = fig.add_subplot(1, len(records), k + 1, projection="3d")
        draw_run(ax, env, rec, seed=seed)
    return save_figure(fig, path)
