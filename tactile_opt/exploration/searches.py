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
               cone from the end effector containing no touched point (by default of an
               identified primitive, and re-solved away from where the map predicts an
               explored wall: :class:`BestConeOptions`)
=============  =============================================================================
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.best_cone import AllowedCone, BestConeSolver
from tactile_opt.exploration.information import first_exits
from tactile_opt.exploration.motions import Line, Motion
from tactile_opt.exploration.options import (
    ANGLE,
    COUNT,
    FLAG,
    NONNEGATIVE,
    REPEATS,
    NoOptions,
    option,
)
from tactile_opt.exploration.phased import PhasedOptions, PhasedStrategy
from tactile_opt.exploration.predicted_walls import touch_free_sides
from tactile_opt.exploration.strategy import Outcome, Strategy, View

__all__ = [
    "BestConeOptions",
    "BestConeSearch",
    "RandomOptions",
    "RandomSearch",
    "SemiRandomSearch",
    "UsdOptions",
    "UsdSearch",
]

#: Best Cone's default jump cone: 80° about the free-side normal [rad].
_DEFAULT_ALLOWED = 1.3962634015954636


@dataclass(frozen=True)
class RandomOptions(NoOptions):
    """``random`` takes no options."""

    strategy: ClassVar[str] = "random"


class RandomSearch(Strategy):
    """After each touch, move in a random direction until contact (the paper's baseline)."""

    name = "random"
    Options = RandomOptions

    def __init__(self, *, rng: np.random.Generator, **options: Any) -> None:
        super().__init__(rng=rng, **options)
        self._away: FloatArray | None = None

    def next_path(self, view: View) -> Sequence[Motion]:
        return [Line(self.random_direction(self._away, view=view))]

    def observe(self, outcome: Outcome, view: View) -> None:
        hit = outcome.touch_result
        self._away = None if hit is None else -np.asarray(hit.touch.approach)


@dataclass(frozen=True)
class UsdOptions(PhasedOptions):
    """Options of ``usd``: as :class:`PhasedOptions`, with lattices grown to 400 vertices."""

    strategy: ClassVar[str] = "usd"

    max_usd_points: int = option(
        400, COUNT, "most vertices of one lattice (USD grows a lattice until it is exhausted)"
    )


class UsdSearch(PhasedStrategy):
    """USD alone: the lattice grows until exhausted, then a random jump to fresh ground."""

    name = "usd"
    Options = UsdOptions
    jump_after_usd = False

    def jump_direction(self, view: View) -> FloatArray:
        return self.random_direction(self.away_from_wall(), view=view)


class SemiRandomSearch(PhasedStrategy):
    """USD until the current primitive is identified, then random jumps."""

    name = "semi-random"

    def jump_direction(self, view: View) -> FloatArray:
        return self.random_direction(self.away_from_wall(), view=view)


#: Times a grazing Best Cone jump is re-solved in a narrower cap (see ``min_jump``).
_JUMP_RETRIES = 4
#: Step off the wall along its free-side normal from which a jump's re-touch is predicted [m].
_OFF_WALL = 0.005


@dataclass(frozen=True)
class BestConeOptions(PhasedOptions):
    """Options of ``best-cone``: :class:`PhasedOptions` and the jump's cones.

    ``allowed_half_angle``: jumps are restricted to the cone of this half-angle [rad] around
    the free-side normal of the wall just touched (default 80°; π, or None, allows every
    direction). Seen from the end effector a few millimetres off the wall, the rock behind the
    wall holds no touched point, so the unrestricted widest empty cone often points straight
    back into the wall that was just touched. The normal is the map's fitted primitive's at the
    last touch (the reverse approach direction while no primitive explains it).

    ``min_travel``: when the widest empty cone's axis leaves the workspace within this distance
    [m] (the tip is at the workspace boundary), the cone is re-solved within
    ``inward_half_angle`` [rad] of the bisector of the direction into the workspace and the
    wall's free side.

    ``min_jump``: a jump the map predicts to touch the *identified* primitive it starts from
    again within this distance [m] grazes that wall: from a point on a bore's wall every
    touched point of the bore lies on the free side, so the widest empty cone within the
    free-side cap hugs the tangent plane and the jumps creep along an already identified wall
    a centimetre at a time. Such a cone is re-solved within half its angle to the free-side
    normal (up to :data:`_JUMP_RETRIES` times). Default: the USD spacing's default, the step
    a re-touch of the same surface is worth.

    ``seek_unidentified`` (beyond the paper): only the touches of *identified* primitives
    bound the cone. The touches of a primitive not yet identified (or of none) leave their
    directions open, so the jumps go back to the walls that still need touches. In a reducer
    the short taper's touches, seen from the pipes, otherwise close the directions towards it.
    The widest cone then lies in the pipes' gaps, and the jumps land on the identified pipes
    (development draw 8505 of the reducer, traced: 177 of its 250 touches were jumps, 173 of
    them on the pipes, in streaks of up to 65; the taper never within 1 %).

    ``avoid_explored`` (beyond the paper): a jump that the map predicts
    (:func:`~tactile_opt.exploration.information.first_exits`, free sides from the touches'
    approach directions) to touch an identified primitive within ``spacing`` of that
    primitive's touches adds no new ground. A primitive not yet identified counts within
    ``spacing / 2``, so the jumps do not all land on one spot of it. The predicted landing
    point is then added to the touched points and the cone is solved again, up to this many
    times. The last cone with room in the workspace is taken.
    """

    strategy: ClassVar[str] = "best-cone"

    allowed_half_angle: float = option(
        _DEFAULT_ALLOWED,
        ANGLE,
        "jumps keep within this half-angle of the free-side normal of the wall just touched "
        "[rad] (pi: every direction)",
    )
    min_travel: float = option(
        0.02, NONNEGATIVE, "a jump needs this much room in the workspace, else it turns inward [m]"
    )
    inward_half_angle: float = option(
        1.0, ANGLE, "half-angle of the cone of an inward jump at the workspace boundary [rad]"
    )

    min_jump: float = option(
        0.08,
        NONNEGATIVE,
        "a jump predicted to re-touch the identified wall it starts from within this distance "
        "is turned towards the wall's normal [m] (0: never)",
    )
    seek_unidentified: bool = option(
        True, FLAG, "the touches of primitives not yet identified do not bound the cone"
    )
    avoid_explored: int = option(
        4,
        REPEATS,
        "re-solve a jump the map predicts to land next to a wall's touches (within spacing of "
        "an identified wall's, spacing/2 of another's), with that landing point as a touched "
        "point, up to this many times (0: never)",
    )

    def _normalise(self, name: str, value: Any) -> Any:
        return math.pi if name == "allowed_half_angle" and value is None else value


class BestConeSearch(PhasedStrategy):
    """USD until the current primitive is identified, then Best Cone jumps.

    Options: :class:`BestConeOptions`.
    """

    name = "best-cone"
    Options = BestConeOptions
    allowed_half_angle: float
    min_travel: float
    inward_half_angle: float

    def __init__(self, *, rng: np.random.Generator, **options: Any) -> None:
        super().__init__(rng=rng, **options)
        self.solver = BestConeSolver()
        self.last_cone = None
        self._free_at: dict[int, FloatArray] = {}

    def observe(self, outcome: Outcome, view: View) -> None:
        super().observe(outcome, view)
        hit, upd = outcome.touch_result, outcome.update
        if hit is not None and upd is not None and upd.index is not None:
            self._free_at[int(upd.index)] = -np.asarray(hit.touch.approach, dtype=float)

    def jump_direction(self, view: View) -> FloatArray:
        points = view.map.points
        if len(points) == 0:
            return self.random_direction(view=view)
        away = self.wall_normal(view)
        # touched points at the tip itself carry no direction
        far = np.linalg.norm(points - view.position, axis=1) > 1e-6
        if self.seek_unidentified:
            # only the touches of identified primitives bound the cone: those of a primitive
            # not yet identified, or of none, leave their directions open
            closed = np.zeros(len(points), dtype=bool)
            for mp in view.map.primitives:
                if view.identified(mp.id):
                    closed[np.asarray(mp.indices, dtype=int)] = True
            if np.any(far & closed):
                far &= closed
        cap = self.allowed_half_angle
        for _ in range(_JUMP_RETRIES + 1):
            allowed = AllowedCone(away, cap) if cap < math.pi and away is not None else None
            cone = self.solver.solve(view.position, points[far], allowed=allowed)
            if away is None or not self._grazes(view, cone.direction, away):
                break
            cap = 0.5 * min(cap, float(np.arccos(np.clip(cone.direction @ away, -1.0, 1.0))))
        if self._room(view, cone.direction) < self.min_travel:
            # the widest empty cone leaves the workspace at once (the tip is at its boundary):
            # choose within a cap between the direction into the workspace and the free side
            # of the wall, so the jump neither leaves the workspace nor re-enters the wall
            axis = _inward(view)
            if away is not None:
                both = axis + away
                axis = both / np.linalg.norm(both) if np.linalg.norm(both) > 1e-9 else away
            inward = AllowedCone(axis, self.inward_half_angle)
            cone = self.solver.solve(view.position, points[far], allowed=inward)
            if self._room(view, cone.direction) < self.min_travel:
                return self.random_direction(away, view=view)
        if self.avoid_explored and view.map.primitives:
            allowed = AllowedCone(away, cap) if cap < math.pi and away is not None else None
            cone = self._unexplored(view, cone, points[far], allowed)
        self.last_cone = cone
        return np.asarray(cone.direction)

    def _unexplored(
        self, view: View, cone: Any, points: FloatArray, allowed: AllowedCone | None
    ) -> Any:
        """``cone``, re-solved while the map predicts it to land on explored ground
        (``avoid_explored``, see :class:`BestConeOptions`): each such landing joins the touched
        ``points`` (N, 3) as a blocker; the last re-solve with room in the workspace is kept."""
        sides = touch_free_sides(view, self._free_at, view.position[None, :])
        blockers: list[FloatArray] = []
        room = self._room(view, cone.direction)
        for _ in range(self.avoid_explored):
            landing = self._explored_landing(view, np.asarray(cone.direction), sides, room)
            if landing is None:
                break
            blockers.append(landing)
            trial = self.solver.solve(view.position, np.vstack([points, *blockers]),
                                      allowed=allowed)  # fmt: skip
            trial_room = self._room(view, trial.direction)
            if trial_room < self.min_travel:
                break
            cone, room = trial, trial_room
        return cone

    def _explored_landing(
        self, view: View, direction: FloatArray, sides: list[float], room: float
    ) -> FloatArray | None:
        """Where the map predicts a jump along ``direction`` (with ``room`` [m] in the
        workspace) to touch a primitive next to its own touches: within ``spacing`` of an
        identified primitive's, within ``spacing / 2`` of one not yet identified (None:
        elsewhere, or no predicted touch within the workspace). ``sides``: the map primitives'
        free sides (:func:`touch_free_sides`), the same for every re-solve of one jump."""
        prims = view.map.primitives
        pts = view.map.points
        t, k = first_exits([mp.primitive for mp in prims], sides, view.position,
                           direction[None, :], np.array([room]))  # fmt: skip
        if not np.isfinite(t[0]):
            return None
        mp = prims[int(k[0])]
        q = view.position + float(t[0]) * direction
        near = float(np.min(np.linalg.norm(pts[np.asarray(mp.indices)] - q, axis=1)))
        # an identified wall is explored within a lattice spacing of its touches; a wall not
        # yet identified wants touches elsewhere than where it has them
        reach = self.spacing if view.identified(mp.id) else 0.5 * self.spacing
        return q if near < reach else None

    def _grazes(self, view: View, direction: FloatArray, away: FloatArray) -> bool:
        """Whether the map predicts a jump along ``direction`` to touch the identified
        primitive of the last touch again within ``min_jump`` (see :class:`BestConeOptions`)."""
        if self.min_jump <= 0.0 or self._last_touch is None:
            return False
        mp = view.map.explains(self._last_touch)
        if mp is None or not view.identified(mp.id):
            return False
        start = view.position + _OFF_WALL * away  # on the free side, clear of the noise
        side = 1.0 if float(mp.primitive.signed_distance(start[None, :])[0]) > 0 else -1.0
        t, _ = first_exits(
            [mp.primitive], [side], start, np.asarray(direction)[None, :],
            np.array([self.min_jump]),
        )
        return bool(np.isfinite(t[0]) and t[0] < self.min_jump)

    @staticmethod
    def _room(view: View, direction: FloatArray) -> float:
        d = np.asarray(direction, dtype=float)[None, :]
        return float(view.workspace.exit_distance(view.position[None, :], d)[0])


def _inward(view: View) -> FloatArray:
    """Unit direction from the tip into its workspace: towards the nearest shoulder position
    when the tip is beyond the middle of the reach shell, away from it when inside."""
    ws = view.workspace
    s = float(ws.shoulder_for(view.position[None, :])[0])
    nearest = ws.shoulder + s * ws.stroke_axis
    rel = nearest - view.position
    dist = float(np.linalg.norm(rel))
    if dist < 1e-9:
        return -ws.stroke_axis if s > 0.5 * ws.stroke else ws.stroke_axis
    mid = 0.5 * (ws.inner_radius + ws.outer_radius)
    return rel / dist if dist > mid else -rel / dist
