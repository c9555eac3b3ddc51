r"""The nearest-point parameterisation shared by sphere, cylinder and cone (numpy only).

Following Lukács, Marshall & Martin (1998), these surfaces are written through the surface
point ``ρ n`` nearest the local origin and the curvature ``κ = 1/r`` of the section there; the
geometric distance of a local point ``p`` (``q = p − ρ n``) is

.. math:: d = \frac{2f}{1 + \sqrt{1 + 2κf}}, \qquad f = \tfrac{κ}{2}|q_⊥|^2 − q·n,

with ``q_⊥ = q`` for a sphere and ``q`` minus its axial part for a cylinder (the cone adds its
half-angle, see :mod:`~tactile_opt.kinds.cone`). Nothing divides by ``κ``, so the expression
stays finite as the surface flattens to a plane (``κ → 0``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.kinds.algebraic import pca
from tactile_opt.kinds.base import Start
from tactile_opt.kinds.frames import frame_from_axes

__all__ = [
    "FLAT_CURVATURE",
    "MIN_HALF_ANGLE",
    "centre_and_radius",
    "faithful",
    "flat_note",
    "nearest_point_start",
    "plane_start",
]

#: Curvatures (in local units) smaller than this are treated as flat when a primitive is built.
FLAT_CURVATURE = 1e-9
#: Cone half-angles smaller than this [rad] are treated as a cylinder when a cone is built.
MIN_HALF_ANGLE = 1e-9


def faithful(ca: Any, kappa: Any, f: Any) -> Any:
    """``(√(1 + 2κf) − 1)/κ`` written as ``2f / (1 + √(1 + 2κf))`` (finite at κ = 0)."""
    return 2.0 * f / (1.0 + ca.sqrt(ca.fmax(1.0 + 2.0 * kappa * f, 0.0)))


def centre_and_radius(
    theta: FloatArray, rot: FloatArray, kappa_index: int
) -> tuple[FloatArray, float, FloatArray, float]:
    """Unit ``n``, signed (clamped) ``κ``, centre ``(ρ + 1/κ) n`` and radius ``|1/κ|`` (local)."""
    n = rot[:, 0]
    kappa = float(theta[kappa_index])
    k = kappa if abs(kappa) > FLAT_CURVATURE else np.copysign(FLAT_CURVATURE, kappa or 1.0)
    return n, k, (theta[0] + 1.0 / k) * n, abs(1.0 / k)


def nearest_point_start(
    centre: FloatArray, radius: float, axis: FloatArray | None
) -> tuple[tuple[float, float], FloatArray]:
    """``(ρ, κ)`` and ``R0`` of a sphere / cylinder whose centre (or axis foot) is ``centre``
    (local units, perpendicular to ``axis`` for a cylinder)."""
    nc = np.linalg.norm(centre)
    if nc > 1e-12:
        n = centre / nc
    else:
        n = frame_from_axes(axis)[:, 1] if axis is not None else np.array([0.0, 0.0, 1.0])
    return (float(nc - radius), 1.0 / radius), frame_from_axes(n, axis)


def flat_note(theta: FloatArray, kappa_index: int) -> list[str]:
    """The note of a fit whose curvature vanished."""
    if abs(theta[kappa_index]) < 1e-9:
        return ["curvature ~ 0: the surface is flat (radius clamped)"]
    return []


def plane_start(points: FloatArray, weights: FloatArray, dof: int) -> Start:
    """A flat (``κ = 0``) start of ``dof`` parameters on the PCA plane."""
    m, _, e = pca(points, weights)
    n = e[:, 2]
    theta = np.zeros(dof)
    theta[0] = m @ n
    return theta, frame_from_axes(n)
