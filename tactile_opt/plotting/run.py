"""Figure 8 of the paper, for any run: the true walls, the tip path, the touches coloured by the
primitive they were mapped to (named by its matched wall label), wire meshes of the fitted
primitives and their intersection curves."""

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
    from tactile_opt.exploration.record import MappedSummary

__all__ = [
    "dimensions_text",
    "draw_run",
    "map_intersections",
    "plot_runs",
    "primitive_label",
    "run_view_box",
    "surface_mesh",
]


def surface_mesh(
    primitive: Primitive, support: FloatArray, *, margin: float = 0.02, n: int = 24
) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    """A parametric mesh (X, Y, Z) of ``primitive`` over the region its ``support`` points span
    (plus ``margin`` [m]): the kind's :meth:`~tactile_opt.kinds.PrimitiveKind.mesh`; None if
    there is nothing to draw."""
    s = np.asarray(support, dtype=float).reshape(-1, 3)
    return kind_of(primitive).mesh(primitive, s, margin, n)


def primitive_label(summary: MappedSummary, truth: Primitive | None = None) -> str:
    """A legend entry for a mapped primitive: its matched wall label (else ``kind #id``), kind,
    dimensions (lengths in cm, angles in degrees; the true value beside each where known) and
    touch count, e.g. ``main_bore: cylinder r 11.57 cm (true 11.50), 34 touches``."""
    name = summary.matched_label or f"{summary.kind} #{summary.id}"
    what = " ".join([summary.kind, dimensions_text(summary, truth)]).rstrip()
    return f"{name}: {what}, {summary.n_points} touches"


def dimensions_text(summary: MappedSummary, truth: Primitive | None = None) -> str:
    """A mapped primitive's dimensions, lengths in cm and angles in degrees, each with the true
    value beside it where ``truth`` is given (``r 11.57 cm (true 11.50)``; empty for a
    plane)."""
    true_dims = truth.dimensions() if truth is not None else {}
    dims = []
    for key, val in summary.dimensions.items():
        angle = "angle" in key
        scale, unit, short = (np.degrees(1.0), "°", key) if angle else (100.0, " cm", key[0])
        ref = f" (true {true_dims[key] * scale:.2f})" if key in true_dims else ""
        dims.append(f"{short} {val * scale:.2f}{unit}{ref}")
    return ", ".join(dims)


def run_view_box(record: RunRecord, *, margin: float = 0.03) -> tuple[FloatArray, FloatArray]:
    """The box a run's picture shows: its touches and tip path, plus ``margin`` [m]."""
    pts = np.vstack([e for e in (record.touch_points, record.path) if len(e)])
    return pts.min(axis=0) - margin, pts.max(axis=0) + margin


def _palette() -> list[str]:
    import matplotlib.pyplot as plt

    return list(plt.rcParams["axes.prop_cycle"].by_key()["color"])


def _draw_truth(ax, env: Environment, box, colour_of: dict[str, str], seed: int) -> None:
    """The true walls as light points of the colour of the primitive matched to each (grey
    where none was)."""
    walls = wall_points(env, np.random.default_rng(seed), n=12000, bounds=box)
    for label, pts in walls.items():
        if len(pts):
            ax.scatter(*pts.T, s=3.0, alpha=0.35, color=colour_of.get(label, "0.55"),
                       edgecolor="none", rasterized=True, label=f"true wall {label}")  # fmt: skip


def _draw_map(ax, env: Environment, record: RunRecord, colours: list[str]) -> None:
    """Touches by mapped primitive, the fitted wire meshes and the unexplained touches."""
    truth = env.ground_truth
    assigned = np.zeros(record.n_touches, dtype=bool)
    for k, summ in enumerate(record.primitives):
        col = colours[k % len(colours)]
        idx = np.asarray(summ.point_indices, dtype=int)
        assigned[idx] = True
        mesh = surface_mesh(summ.primitive(), record.touch_points[idx])
        if mesh is not None:
            ax.plot_wireframe(*mesh, color=col, lw=0.4, alpha=0.45)
        if len(idx):
            label = primitive_label(summ, truth.get(summ.matched_label or ""))
            ax.scatter(*record.touch_points[idx].T, s=18, color=col, edgecolor="k", lw=0.4,
                       depthshade=False, label=label)  # fmt: skip
    if (~assigned).any():
        label = f"unexplained ({int((~assigned).sum())} touches)"
        ax.scatter(*record.touch_points[~assigned].T, s=16, color="w", edgecolor="k",
                   depthshade=False, label=label)  # fmt: skip


def _clip_to_box(curve: FloatArray, box) -> list[FloatArray]:
    """The runs of a polyline's points inside ``box`` (split where it leaves)."""
    inside = np.all((curve >= box[0]) & (curve <= box[1]), axis=1)
    cuts = np.flatnonzero(np.diff(inside.astype(int))) + 1
    return [seg for seg, keep in zip(np.split(curve, cuts), np.split(inside, cuts), strict=True)
            if keep[0] and len(seg) > 1]  # fmt: skip


def map_intersections(record: RunRecord, box) -> list[tuple[str, list[FloatArray]]]:
    """The intersection curves of every pair of primitives of a run's final map, clipped to
    ``box`` (lower, upper corners [m]): ``[(label, [(M, 3) polylines]), ...]`` with labels
    such as ``intersection main_bore ∩ lateral_bore``; pairs without a curve in the box (or
    without an intersection routine) are left out."""
    from tactile_opt.errors import TactileOptError
    from tactile_opt.fitting import intersection_curves

    fitted = [s.primitive() for s in record.primitives]
    names = [s.matched_label or f"{s.kind} #{s.id}" for s in record.primitives]
    out = []
    for i in range(len(fitted)):
        for j in range(i + 1, len(fitted)):
            try:
                curves = intersection_curves(fitted[i], fitted[j], n=256)
            except (TactileOptError, np.linalg.LinAlgError):
                continue
            polylines = (np.asarray(c, dtype=float).reshape(-1, 3) for c in curves)
            segments = [seg for c in polylines for seg in _clip_to_box(c, box)]
            if segments:
                out.append((f"intersection {names[i]} ∩ {names[j]}", segments))
    return out


def draw_run(
    ax,
    env: Environment,
    record: RunRecord,
    *,
    seed: int = 0,
    truth: bool = True,
    curves: bool = True,
) -> None:
    """Draw one run on 3-D axes.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    env : Environment
        The environment the run mapped (its true walls and labels).
    record : RunRecord
    seed : int
        Seed of the random wall points drawn for the true walls.
    truth : bool
        Draw the true walls (light points coloured like the matched primitive).
    curves : bool
        Draw the intersection curves of the fitted primitives.
    """
    colours = _palette()
    box = run_view_box(record)
    colour_of = {s.matched_label: colours[k % len(colours)]
                 for k, s in enumerate(record.primitives) if s.matched_label}  # fmt: skip
    if truth:
        _draw_truth(ax, env, box, colour_of, seed)
    ax.plot(*record.path.T, color="0.3", lw=0.6, label=f"tip path ({record.path_length:.2f} m)")
    if len(record.path):
        ax.scatter(*record.path[0], marker="^", s=40, color="k", label="start")
    _draw_map(ax, env, record, colours)
    for label, segments in map_intersections(record, box) if curves else ():
        for k, seg in enumerate(segments):
            ax.plot(*seg.T, color="k", lw=1.6, label=None if k else label)
    set_metric_box(ax, np.vstack(box), max_ratio=2.5, max_ticks=7)
    for axis, name in zip((ax.xaxis, ax.yaxis, ax.zaxis), "xyz", strict=True):
        axis.set_label_text(f"{name} [m]")
        axis.labelpad = 10
    ax.tick_params(labelsize="small", pad=4)
    verdict = "identified" if record.identified else f"not identified ({record.stop_reason})"
    ax.set_title(
        f"{env.name} · {record.strategy.get('name')} · seed {record.seed}\n"
        f"{record.n_touches} touches, {record.path_length:.2f} m path, {verdict}",
        fontsize="medium",
    )
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: labels[i].startswith(("tip", "start", "true")))
    legend = ax.legend([handles[i] for i in order], [labels[i] for i in order],
                       loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize="x-small",
                       frameon=False)  # fmt: skip
    for handle in legend.legend_handles:  # wall points are tiny and faint: show them plainly
        if hasattr(handle, "set_sizes"):
            handle.set_sizes([24])
            handle.set_alpha(1.0)


def plot_runs(
    env: Environment,
    records: Sequence[RunRecord],
    path: str | Path,
    *,
    seed: int = 0,
    truth: bool = True,
) -> Path:
    """Runs side by side (the paper's Figure 8 shows USD and Best Cone), written to ``path``
    (PNG, atomically); ``truth`` draws the true walls."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.0 * len(records), 8.0))
    for k, rec in enumerate(records):
        ax = fig.add_subplot(1, len(records), k + 1, projection="3d")
        ax.view_init(elev=18, azim=-60)
        draw_run(ax, env, rec, seed=seed, truth=truth)
    fig.subplots_adjust(left=0.0, right=1.0, top=0.95, bottom=0.22, wspace=0.05)
    return save_figure(fig, path)
