"""The four strategies of the paper: USD, Random, Semi-random and Best Cone (numpy + the
Best Cone program).

=============  =============================================================================
``usd``        the USD lattice alone, grown until exhausted; then a random jump to a surface
               no lattice covers yet, and a new lattice there ("maps the whole environment
               at a density")
``random``     after each touch, a random direction (away from the wall just touched, with
               room to move in the workspace) until contact
``semi-random``USD until the current primitive is identified, then a random direction
``best-cone``  USD until the current primitive is identified, then the axis of the widest
               cone from the end effector containing no touched point
=============  =============================================================================
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.best_cone import AllowedCone, BestConeSolver
from tactile_opt.exploration.motions import Line, Motion
from tactile_opt.exploration.phased import PhasedStrategy
from tactile_opt.exploration.strategy import Outcome, Strategy, View

__all__ = ["BestConeSearch", "RandomSearch", "SemiRandomSearch", "UsdSearch"]


class RandomSearch(Strategy):
    """After each touch, move in a random direction until contact (the paper's baseline)."""

    name = "random"

    def __init__(self, *, rng: np.random.Generator) -> None:
        super().__init__(rng=rng)
        self._away: FloatArray | None = None

    def next_path(self, view: View) -> Sequence[Motion]:
        return [Line(self.random_direction(self._away, view=view))]

    def observe(self, outcome: Outcome, view: View) -> None:
        hit = outcome.touch_result
        self._away = None if hit is None else -np.asarray(hit.touch.approach)


class UsdSearch(PhasedStrategy):
    """USD alone: the lattice grows until exhausted, then a random jump to fresh ground."""

    name = "usd"

    def __init__(
        self, *, rng: np.random.Generator, spacing: float = 0.05, max_usd_points: int = 400
    ) -> None:
        super().__init__(
            rng=rng, spacing=spacing, max_usd_points=max_usd_points, jump_after_usd=False
        )

    def jump_direction(self, view: View) -> FloatArray:
        return self.random_direction(self.away_from_wall(), view=view)


class SemiRandomSearch(PhasedStrategy):
    """USD until the current primitive is identified, then random jumps."""

    name = "semi-random"

    def jump_direction(self, view: View) -> FloatArray:
        return self.random_direction(self.away_from_wall(), view=view)


class BestConeSearch(PhasedStrategy):
    """USD until the current primitive is identified, then Best Cone jumps.

    Parameters
    ----------
    allowed_half_angle : float, optional
        If given, jumps are restricted to the cone of this half-angle [rad] around the
        direction back from the wall just touched (the paper imposes no such cap).
    """

    name = "best-cone"

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        spacing: float = 0.05,
        max_usd_points: int = 40,
        allowed_half_angle: float | None = None,
    ) -> None:
        super().__init__(rng=rng, spacing=spacing, max_usd_points=max_usd_points)
        self.allowed_half_angle = allowed_half_angle
        self.solver = BestConeSolver()
        self.last_cone = None

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "allowed_half_angle": self.allowed_half_angle}

    def jump_direction(self, view: View) -> FloatArray:
        points = view.map.points
        if len(points) == 0:
            return self.random_direction(view=view)
        allowed = None
        away = self.away_from_wall()
        if self.allowed_half_angle is not None and away is not None:
            allowed = AllowedCone(away, self.allowed_half_angle)
        # touched points closer to the tip than a retraction would make the cone degenerate
        far = np.linalg.norm(points - view.position, axis=1) > 1e-6
        cone = self.solver.solve(view.position, points[far], allowed=allowed)
        self.last_cone = cone
        return np.asarray(cone.direction)
