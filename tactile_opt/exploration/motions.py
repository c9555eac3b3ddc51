"""Motion commands a strategy hands to the prober (numpy only).

A strategy's *path* is a short sequence of motions (for USD: a free move to the start of an
arc, then the arc); :func:`execute` runs it on any :class:`~tactile_opt.probing.Prober` and stops
at the first contact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from tactile_opt._validation import FloatArray, as_positive, as_unit_vector3, as_vector3
from tactile_opt.probing.protocol import Prober
from tactile_opt.probing.touch import ProbeResult

__all__ = ["Arc", "Line", "Motion", "MoveTo", "execute"]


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


Motion = Line | MoveTo | Arc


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
        import numpy as np

        p = prober.position
        return ProbeResult("max_travel", None, np.vstack([p, p]), 0.0, p)
    return prober.move_line(delta / dist, max_travel=dist)
