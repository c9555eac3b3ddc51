"""Figures (the only subpackage that imports matplotlib; it does so lazily)."""

from tactile_opt.plotting.scene import plot_probe_run, wall_points

__all__ = ["plot_probe_run", "wall_points"]
