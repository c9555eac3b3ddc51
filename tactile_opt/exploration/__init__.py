"""Exploration: choosing where to touch next, and the mapping loop.

``explore`` runs a strategy until the map is identified; ``best_cone`` is the exact Best Cone
program. cvxpy and scipy.spatial are imported lazily by the Best Cone solvers.
"""

from tactile_opt.exploration.best_cone import AllowedCone, BestConeSolver, ConeResult, best_cone
from tactile_opt.exploration.design import CrbFloor, WallFloor, crb_floor, touch_floor
from tactile_opt.exploration.gpis import GpisSearch
from tactile_opt.exploration.info_gain import InfoGainSearch
from tactile_opt.exploration.loop import STOP_RULES, explore
from tactile_opt.exploration.motions import Arc, Line, Motion, MoveTo, execute
from tactile_opt.exploration.record import MappedSummary, RunRecord
from tactile_opt.exploration.registry import STRATEGIES, make_strategy
from tactile_opt.exploration.searches import (
    BestConeSearch,
    RandomSearch,
    SemiRandomSearch,
    UsdSearch,
)
from tactile_opt.exploration.strategy import Outcome, Strategy, View
from tactile_opt.exploration.usd import UsdLattice

__all__ = [
    "STOP_RULES",
    "STRATEGIES",
    "AllowedCone",
    "Arc",
    "BestConeSearch",
    "BestConeSolver",
    "ConeResult",
    "CrbFloor",
    "GpisSearch",
    "InfoGainSearch",
    "Line",
    "MappedSummary",
    "Motion",
    "MoveTo",
    "Outcome",
    "RandomSearch",
    "RunRecord",
    "SemiRandomSearch",
    "Strategy",
    "UsdLattice",
    "UsdSearch",
    "View",
    "WallFloor",
    "best_cone",
    "crb_floor",
    "execute",
    "explore",
    "make_strategy",
    "touch_floor",
]
