"""Figures (the only subpackage that imports matplotlib; it does so lazily)."""

from tactile_opt.plotting.run import draw_run, plot_runs, surface_mesh
from tactile_opt.plotting.scene import plot_probe_run, set_metric_box, wall_points

__all__ = [
    "draw_run",
    "plot_probe_run",
    "plot_runs",
    "set_metric_box",
    "surface_mesh",
    "wall_points",
]
