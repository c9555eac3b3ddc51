"""Exploration: choosing where to touch next.

Only the Best Cone program so far; cvxpy and scipy.spatial are imported lazily by its solvers.
"""

from tactile_opt.exploration.best_cone import AllowedCone, BestConeSolver, ConeResult, best_cone

__all__ = ["AllowedCone", "BestConeSolver", "ConeResult", "best_cone"]
