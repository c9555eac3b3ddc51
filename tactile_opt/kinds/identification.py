"""The oracle identification rule, dispatched to each kind (numpy only).

A fitted primitive identifies a ground-truth wall when it is of the same kind, its axis (if
the kind has one) is within :data:`~tactile_opt.kinds.base.MAX_AXIS_ANGLE` of the true one,
its supporting points lie on the wall (median distance within
:data:`~tactile_opt.kinds.base.MATCH_GATE` σ, when points are given) and every dimension error
of :meth:`~tactile_opt.kinds.base.PrimitiveKind.dimension_errors` is within the tolerance: a
relative error for radii and angles, the normal's angle in radians for a plane, both semi-axes
for an elliptic cylinder. These are the semantics of
:func:`tactile_opt.segmentation.identification.oracle_status`.
"""

from __future__ import annotations

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.kinds.base import MAX_AXIS_ANGLE
from tactile_opt.kinds.registry import kind_of

__all__ = ["dimension_errors", "identified"]


def dimension_errors(fitted: Primitive, truth: Primitive) -> dict[str, float]:
    """Per-dimension errors of ``fitted`` against ``truth`` (the truth's kind decides)."""
    return kind_of(truth).dimension_errors(fitted, truth)


def identified(
    fitted: Primitive,
    truth: Primitive,
    tolerance: float,
    *,
    points: FloatArray | None = None,
    sigma: float | None = None,
    max_axis_angle: float = MAX_AXIS_ANGLE,
) -> bool:
    """Whether ``fitted`` identifies ``truth`` within ``tolerance`` (module docstring)."""
    return kind_of(truth).identified(
        fitted, truth, tolerance, points=points, sigma=sigma, max_axis_angle=max_axis_angle
    )
