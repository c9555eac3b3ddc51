"""Motion commands a strategy hands to the prober (numpy only).

A strategy's *path* is a short sequence of motions (for USD: a free move to the start of an
arc, then the arc); :func:`execute` runs it on any :class:`~tactile_opt.probing.Prober` and stops
at the first contact. A :class:`Slide` (the tip pressed onto a wall and moved along it, as an
impedance-controlled arm can) needs a prober with ``move_slide``; :func:`can_slide` says
whether one has it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import (
    FloatArray,
    as_points,
    as_positive,
    as_unit_vector3,
    as_vector3,
    frozen,
)
from tactile_opt.errors import InvalidInputError
from tactile_opt.probing.protocol import Prober
from tactile_opt.probing.touch import ProbeResult

__all__ = ["Arc", "Line", "Motion", "MoveTo", "Slide", "can_slide", "execute"]


@dataclass(frozen=True, eq=False)
class Line:
    """Move straight along ``direction`` until contact (or ``max_travel`` [m])."""

    direction: FloatArray  # (3,) unit
    max_travel: float | None = None  # [m]

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction", as_unit_vector3(self.direction, "Line direction"))
        if self.max_travel is not None:
            object.__setattr__(self, "max_travel", as_positive(self.max_travel, "max_travel"))


@dataclass(frozen=True, eq=False)
class MoveTo:
    """Move straight to ``target`` (a free move; a contact on the way ends it)."""

    target: FloatArray  # (3,) [m]

    def __post_init__(self) -> None:
        object.__setattr__(self, "target", as_vector3(self.target, "MoveTo target"))


@dataclass(frozen=True, eq=False)
class Arc:
    """Rotate the tip about the line (``center``, ``axis``) until contact or ``max_angle``."""

    center: FloatArray  # (3,) [m]
    axis: FloatArray  # (3,) unit
    max_angle: float = math.pi  # [rad]

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_vector3(self.center, "Arc center"))
        object.__setattr__(self, "axis", as_unit_vector3(self.axis, "Arc axis"))
        object.__setattr__(self, "max_angle", as_positive(self.max_angle, "Arc max_angle"))


@dataclass(frozen=True, eq=False)
class Slide:
    """Press the tip onto a wall and slide it along the commanded tip-centre path ``points``.

    From where the tip is, it moves along ``normals[0]`` until it touches the wall (within
    ``reach`` [m]), then follows ``points`` pushed ``press`` [m] into the wall along
    ``normals``: where the wall is, it holds the tip; where it is not (an opening), the tip
    gives way and the slide ends there (``"departed"``); a wall across the path stops it with
    a touch. The slide verifies the wall along its path without a touch per point.

    Parameters
    ----------
    points : (K, 3) array_like
        Commanded tip-centre path on the wall the map predicts, consecutive points at most
        ``0.02`` m apart [m].
    normals : (K, 3) array_like
        Unit normals at ``points``, pointing into the wall.
    press : float
        How far beyond the predicted wall the tip is commanded [m]: a wall farther away than
        that is an opening.
    reach : float
        Longest approach to the first point along ``normals[0]`` [m].
    """

    points: FloatArray  # (K, 3) [m]
    normals: FloatArray  # (K, 3) unit
    press: float = 0.005  # [m]
    reach: float = 0.03  # [m]

    def __post_init__(self) -> None:
        pts = np.array(as_points(self.points, "Slide points"))
        nrm = np.array(as_points(self.normals, "Slide normals"))
        if len(pts) < 2 or nrm.shape != pts.shape:
            raise InvalidInputError(
                f"a Slide needs at least 2 points and one normal per point, got "
                f"{len(pts)} points and {len(nrm)} normals"
            )
        length = np.linalg.norm(nrm, axis=1)
        if not np.all(np.abs(length - 1.0) < 1e-6):
            raise InvalidInputError("Slide normals must be unit vectors")
        if float(np.max(np.linalg.norm(np.diff(pts, axis=0), axis=1))) > _SLIDE_MAX_STEP:
            raise InvalidInputError(
                f"consecutive Slide points must be at most {_SLIDE_MAX_STEP} m apart"
            )
        object.__setattr__(self, "points", frozen(pts))
        object.__setattr__(self, "normals", frozen(nrm))
        object.__setattr__(self, "press", as_positive(self.press, "Slide press"))
        object.__setattr__(self, "reach", as_positive(self.reach, "Slide reach"))


#: Longest step between consecutive points of a :class:`Slide` [m].
_SLIDE_MAX_STEP = 0.02

Motion = Line | MoveTo | Arc | Slide


def can_slide(prober: object) -> bool:
    """Whether ``prober`` can execute a :class:`Slide` (it has ``move_slide``)."""
    return callable(getattr(prober, "move_slide", None))


def execute(prober: Prober, path: Sequence[Motion]) -> list[ProbeResult]:
    """Run the motions of ``path`` in order; stop after the first one that touches.

    Returns
    -------
    list of ProbeResult
        One per motion executed; only the last can hold a touch.
    """
    results: list[ProbeResult] = []
    for motion in path:
        if isinstance(motion, Line):
            r = prober.move_line(motion.direction, max_travel=motion.max_travel)
        elif isinstance(motion, MoveTo):
            r = _move_to(prober, motion.target)
        elif isinstance(motion, Slide):
            if not can_slide(prober):
                raise InvalidInputError(
                    f"{type(prober).__name__} cannot slide along a wall (no move_slide)"
                )
            r = prober.move_slide(  # type: ignore[attr-defined]
                motion.points, motion.normals, press=motion.press, reach=motion.reach
            )
        else:
            r = prober.move_arc(motion.center, motion.axis, max_angle=motion.max_angle)
        results.append(r)
        if r.touch is not None:
            break
    return results


def _move_to(prober: Prober, target: FloatArray) -> ProbeResult:
    delta = target - prober.position
    dist = math.sqrt(float(delta @ delta))
    if dist < 1e-9:
        p = prober.position
        return ProbeResult("max_travel", None, np.vstack([p, p]), 0.0, p)
    return prober.move_line(delta / dist, max_travel=dist)
