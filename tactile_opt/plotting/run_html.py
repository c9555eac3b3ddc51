"""One run in the browser: a self-contained page with the 3-D scene and a replay slider.

The scene (plotly, :func:`run_figure`) holds, in this order: the true walls (light points, one
trace per wall label, unless ``truth=False``), the fitted primitives (translucent surfaces over
the region their touches span), the intersection curves of the fitted primitives (one trace per
pair), the tip path, the start, and the touches coloured by the primitive they were mapped to
(one trace per primitive, then the unexplained ones). The slider below it replays the run: at
position ``k`` the path is drawn up to the ``k``-th touch and only the first ``k`` touches show
(the fitted map is the final one throughout).
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.plotting.html import PALETTE, figure_div, html_table, plotly, write_page
from tactile_opt.plotting.run import (
    dimensions_text,
    map_intersections,
    primitive_label,
    run_view_box,
    surface_mesh,
)
from tactile_opt.plotting.scene import wall_points

if TYPE_CHECKING:
    from tactile_opt.environments import Environment
    from tactile_opt.exploration import RunRecord

__all__ = ["run_figure", "run_page", "touch_path_indices"]

#: Figure id of the scene on the page (the replay script finds it by this id).
SCENE_ID = "run-scene"


def touch_path_indices(record: RunRecord) -> np.ndarray:
    """Index into ``record.path`` of the vertex where each touch happened, shape (T,)
    (nearest vertex to the touch's true point, searched forward along the path, so the indices
    never decrease)."""
    path = np.asarray(record.path, dtype=float)
    out = np.zeros(record.n_touches, dtype=int)
    start = 0
    for k, p in enumerate(np.asarray(record.true_points, dtype=float)):
        rest = path[start:]
        if not len(rest):
            out[k] = len(path) - 1
            continue
        start += int(np.argmin(np.linalg.norm(rest - p, axis=1)))
        out[k] = start
    return out


def _xyz(points: FloatArray) -> dict[str, list[float]]:
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return {"x": p[:, 0].tolist(), "y": p[:, 1].tolist(), "z": p[:, 2].tolist()}


def _wall_traces(go: Any, env: Environment, box, colour_of: dict[str, str], seed: int) -> list:
    walls = wall_points(env, np.random.default_rng(seed), n=4000, bounds=box)
    return [
        go.Scatter3d(**_xyz(pts), mode="markers", name=f"true wall {label}", hoverinfo="name",
                     marker={"size": 1.6, "color": colour_of.get(label, "#8c8c8c"),
                             "opacity": 0.3})
        for label, pts in walls.items()
        if len(pts)
    ]


def _map_traces(go: Any, env: Environment, record: RunRecord) -> tuple[list, list, list]:
    """Surfaces of the fitted primitives, their touch traces, and the touch indices of each."""
    truth = env.ground_truth
    surfaces, touches, groups = [], [], []
    assigned = np.zeros(record.n_touches, dtype=bool)
    for k, summ in enumerate(record.primitives):
        col = PALETTE[k % len(PALETTE)]
        idx = np.sort(np.asarray(summ.point_indices, dtype=int))
        assigned[idx] = True
        label = primitive_label(summ, truth.get(summ.matched_label or ""))
        mesh = surface_mesh(summ.primitive(), record.touch_points[idx])
        if mesh is not None:
            surfaces.append(go.Surface(
                x=mesh[0].tolist(), y=mesh[1].tolist(), z=mesh[2].tolist(),
                surfacecolor=np.zeros_like(mesh[0]).tolist(), colorscale=[[0, col], [1, col]],
                showscale=False, opacity=0.2, name=f"fit {label.split(':')[0]}",
                showlegend=True, legendgroup=str(k), hoverinfo="name",
            ))  # fmt: skip
        touches.append(go.Scatter3d(
            **_xyz(record.touch_points[idx]), mode="markers", name=label, legendgroup=str(k),
            marker={"size": 4, "color": col, "line": {"color": "black", "width": 1}},
        ))  # fmt: skip
        groups.append(idx)
    if (~assigned).any():
        idx = np.flatnonzero(~assigned)
        touches.append(go.Scatter3d(
            **_xyz(record.touch_points[idx]), mode="markers",
            name=f"unexplained ({len(idx)} touches)",
            marker={"size": 4, "color": "white", "line": {"color": "black", "width": 1}},
        ))  # fmt: skip
        groups.append(idx)
    return surfaces, touches, groups


def _curve_traces(go: Any, record: RunRecord, box) -> list:
    traces = []
    for label, segments in map_intersections(record, box):
        pts = np.vstack([np.vstack([s, np.full((1, 3), np.nan)]) for s in segments])
        xyz = {k: [None if np.isnan(v) else v for v in vals] for k, vals in _xyz(pts).items()}
        traces.append(go.Scatter3d(**xyz, mode="lines", name=label,
                                   line={"color": "black", "width": 5}))  # fmt: skip
    return traces


def _scene(box, *, max_ratio: float = 2.5) -> dict[str, Any]:
    """Equal scales on the three axes, except that no side is shorter than ``1 / max_ratio``
    of the longest (as :func:`~tactile_opt.plotting.scene.set_metric_box`), seen from a
    distance that shows the whole box."""
    lo, hi = (np.asarray(b, dtype=float) for b in box)
    span = np.maximum(hi - lo, 1e-6)
    shown = np.maximum(span, span.max() / max_ratio)
    mid = 0.5 * (lo + hi)
    ratio = shown / shown.max()
    axes = {
        f"{n}axis": {"title": {"text": f"{n} [m]"}, "range": [mid[i] - shown[i] / 2,
                                                             mid[i] + shown[i] / 2]}
        for i, n in enumerate("xyz")
    }  # fmt: skip
    return {
        **axes,
        "aspectmode": "manual",
        "aspectratio": dict(zip("xyz", ratio.tolist(), strict=True)),
        "camera": {"eye": {"x": 1.05, "y": -1.05, "z": 0.35}},
    }


def run_figure(
    env: Environment, record: RunRecord, *, truth: bool = True, seed: int = 0
) -> tuple[Any, dict[str, Any]]:
    """The plotly 3-D scene of a run, and the data its replay slider needs.

    Returns
    -------
    fig : plotly.graph_objects.Figure
        The traces in the order of this module's docstring.
    replay : dict
        ``path`` (trace index and the full path), ``cut`` (T + 1 path lengths: the path shown
        with ``k`` touches is its first ``cut[k]`` vertices) and ``groups`` (trace index and
        sorted touch indices of every touch trace).
    """
    go = plotly()
    box = run_view_box(record)
    colour_of = {s.matched_label: PALETTE[k % len(PALETTE)]
                 for k, s in enumerate(record.primitives) if s.matched_label}  # fmt: skip
    walls = _wall_traces(go, env, box, colour_of, seed) if truth else []
    surfaces, touches, groups = _map_traces(go, env, record)
    curves = _curve_traces(go, record, box)
    path = go.Scatter3d(**_xyz(record.path), mode="lines",
                        name=f"tip path ({record.path_length:.2f} m)",
                        line={"color": "#4d4d4d", "width": 2})  # fmt: skip
    start = go.Scatter3d(**_xyz(record.path[:1]), mode="markers", name="start",
                         marker={"symbol": "diamond", "size": 5, "color": "black"})  # fmt: skip
    traces = [*walls, *surfaces, *curves, path, start, *touches]
    verdict = "identified" if record.identified else f"not identified ({record.stop_reason})"
    fig = go.Figure(data=traces)
    fig.update_layout(
        title={"text": f"{env.name} · {record.strategy.get('name')} · seed {record.seed}: "
                       f"{record.n_touches} touches, {record.path_length:.2f} m, {verdict}"},
        scene=_scene(box),
        legend={"itemsizing": "constant"}, margin={"l": 0, "r": 0, "t": 50, "b": 0},
        uirevision="replay",
    )  # fmt: skip
    at = touch_path_indices(record)
    first = len(traces) - len(touches)
    replay = {
        "path": {"trace": len(walls) + len(surfaces) + len(curves), **_xyz(record.path)},
        "cut": [1, *(at + 1).tolist()[: max(record.n_touches - 1, 0)], len(record.path)]
        if record.n_touches else [len(record.path)],
        "groups": [{"trace": first + j, "idx": g.tolist(), **_xyz(record.touch_points[g])}
                   for j, g in enumerate(groups)],
    }  # fmt: skip
    return fig, replay


_REPLAY_JS = """
(function () {
  const R = %(data)s;
  const gd = document.getElementById(R.div);
  const slider = document.getElementById(R.div + "-slider");
  const label = document.getElementById(R.div + "-label");
  const button = document.getElementById(R.div + "-play");
  const T = R.cut.length - 1;
  function show(k) {
    const x = [], y = [], z = [], traces = [];
    const c = R.cut[k];
    x.push(R.path.x.slice(0, c)); y.push(R.path.y.slice(0, c)); z.push(R.path.z.slice(0, c));
    traces.push(R.path.trace);
    for (const g of R.groups) {
      let n = 0;
      while (n < g.idx.length && g.idx[n] < k) n++;
      x.push(g.x.slice(0, n)); y.push(g.y.slice(0, n)); z.push(g.z.slice(0, n));
      traces.push(g.trace);
    }
    slider.value = k;
    label.textContent = "touches shown: " + k + " / " + T;
    return Plotly.restyle(gd, {x: x, y: y, z: z}, traces);
  }
  let timer = null;
  function stop() { clearInterval(timer); timer = null; button.textContent = "▶ play"; }
  slider.addEventListener("input", function () { stop(); show(+slider.value); });
  button.addEventListener("click", function () {
    if (timer !== null) { stop(); return; }
    if (+slider.value >= T) slider.value = 0;
    button.textContent = "❚❚ pause";
    timer = setInterval(function () {
      if (+slider.value >= T) { stop(); return; }
      slider.value = +slider.value + 1; show(+slider.value);
    }, 250);
  });
  window.tactileReplay = show;
})();
"""


def _script_json(value: Any) -> str:
    """JSON safe inside a ``<script>`` element (no ``</`` to close it early)."""
    return json.dumps(value, allow_nan=False).replace("</", "<\\/")


def _slider(n_touches: int) -> str:
    return (
        f'<div style="display:flex;gap:1em;align-items:center;margin:0.5em 0">'
        f'<button id="{SCENE_ID}-play" type="button">▶ play</button>'
        f'<input id="{SCENE_ID}-slider" type="range" min="0" max="{n_touches}" '
        f'value="{n_touches}" step="1" style="flex:1" aria-label="touches shown">'
        f'<span id="{SCENE_ID}-label">touches shown: {n_touches} / {n_touches}</span></div>'
    )


def run_page(
    env: Environment,
    record: RunRecord,
    path: str | Path,
    *,
    truth: bool = True,
    seed: int = 0,
    notes: str = "",
) -> Path:
    """Write one self-contained HTML page of a run to ``path`` (atomically): the 3-D scene of
    :func:`run_figure`, a slider (and a play button) that replays the run touch by touch, and
    the table of the final map. ``notes`` is extra text shown under the title."""
    fig, replay = run_figure(env, record, truth=truth, seed=seed)
    replay["div"] = SCENE_ID
    truth = env.ground_truth
    rows = [
        [s.matched_label or "-", s.kind, str(s.n_points),
         dimensions_text(s, truth.get(s.matched_label or "")) or "–"]
        for s in record.primitives
    ]  # fmt: skip
    table = html_table(["matched wall", "kind", "touches", "fitted dimensions (true)"], rows)
    parts = [
        f'<p class="note">{html.escape(notes)}</p>' if notes else "",
        figure_div(fig, SCENE_ID, height=720),
        _slider(record.n_touches),
        "<script>" + _REPLAY_JS % {"data": _script_json(replay)} + "</script>",
        "<h2>Final map</h2>" + table,
    ]
    return write_page(path, f"tactile-opt run: {env.name}, {record.strategy.get('name')}", parts)
