"""Figures (the only subpackage that imports matplotlib; it does so lazily)."""

from tactile_opt.plotting.run import draw_run, plot_runs, surface_mesh
from tactile_opt.plotting.scene import plot_probe_run, set_metric_box, wall_points
from tactile_opt.plotting.studies import plot_grouped_bars, plot_mean_band, plot_rate_band

__all__ = [
    "draw_run",
    "plot_grouped_bars",
    "plot_mean_band",
    "plot_probe_run",
    "plot_rate_band",
    "plot_runs",
    "set_metric_box",
    "surface_mesh",
    "wall_points",
]
