"""Figures (the only subpackage that imports matplotlib, and plotly for the interactive pages;
both lazily).

PNG figures: :mod:`~tactile_opt.plotting.run` (a run, Figure 8 style), :mod:`.scene` (probe
runs), :mod:`.studies` (study charts), :mod:`.gains`, :mod:`.arm_picture`. Self-contained HTML
pages (the ``html`` extra): :mod:`.run_html` (a run in 3-D with a replay slider) and
:mod:`.html` (page assembly and study charts).
"""

from tactile_opt.plotting.run import (
    draw_run,
    map_intersections,
    plot_runs,
    primitive_label,
    run_view_box,
    surface_mesh,
)
from tactile_opt.plotting.scene import plot_probe_run, set_metric_box, wall_points
from tactile_opt.plotting.studies import plot_grouped_bars, plot_mean_band, plot_rate_band

__all__ = [
    "draw_run",
    "map_intersections",
    "plot_grouped_bars",
    "plot_mean_band",
    "plot_probe_run",
    "plot_rate_band",
    "plot_runs",
    "primitive_label",
    "run_view_box",
    "set_metric_box",
    "surface_mesh",
    "wall_points",
]
