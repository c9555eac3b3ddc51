r"""Local frames and rotations shared by the minimal parameterisations (numpy only).

Every fit works in a *local frame*: points are shifted to an origin ``o`` (the data point
nearest the weighted centroid) and divided by a length ``L`` (their RMS distance from the
centroid), so parameters are O(1). Directions are written as a fixed reference rotation
``R0`` (columns ``n0, a0, b0``) times a Cayley rotation of a small vector ``ω``:

.. math:: R(ω) = R_0\,\Bigl(I + \tfrac{2}{1 + ω·ω}(W + W^2)\Bigr),\quad W = [ω]_×,

with ``n = R e1``, ``a = R e2`` and ``b = R e3``. After every solve ``R0`` is moved to the
solution and ``ω`` reset to 0 (a warm start), so ``ω`` never travels far from 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray, frozen
from tactile_opt.errors import InvalidInputError

__all__ = [
    "LocalFrame",
    "any_perpendicular",
    "cayley",
    "frame_from_axes",
    "local_frame",
    "perpendicular_foot",
    "skew",
]


@dataclass(frozen=True)
class LocalFrame:
    """The similarity ``x_local = (x − origin) / scale`` used by a fit.

    Attributes
    ----------
    origin : (3,) ndarray
        World point mapped to the local origin [m].
    scale : float
        Length unit of the local frame [m].
    """

    origin: FloatArray  # (3,) [m]
    scale: float  # [m]

    def __post_init__(self) -> None:
        o = np.array(self.origin, dtype=float)
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise InvalidInputError(f"LocalFrame origin must be a finite (3,) vector, got {o}")
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise InvalidInputError(f"LocalFrame scale must be finite and > 0, got {self.scale}")
        object.__setattr__(self, "origin", frozen(o))

    def to_local(self, points: FloatArray) -> FloatArray:
        """World points (N, 3) [m] to local coordinates (N, 3) [1]."""
        return (points - self.origin) / self.scale

    def to_world(self, points: FloatArray) -> FloatArray:
        """Local coordinates (N, 3) back to world points [m]."""
        return points * self.scale + self.origin


def local_frame(points: FloatArray, weights: FloatArray) -> LocalFrame:
    """The local frame of a point set: origin at the (positively weighted) data point nearest
    the weighted centroid, scale the RMS distance from the centroid [m].

    Putting the origin on the data (not at the centroid) keeps the nearest-point
    parameterisation regular even for a full sphere or a full turn of a cylinder, whose
    centroid would sit on the centre or the axis.
    """
    live = weights > 0
    p = points[live]
    w = weights[live] / np.sum(weights[live])
    centroid = w @ p
    d2 = np.sum((p - centroid) ** 2, axis=1)
    scale = float(np.sqrt(w @ d2))
    return LocalFrame(p[int(np.argmin(d2))], scale if scale > 0 else 1.0)


def skew(w: FloatArray) -> FloatArray:
    """The cross-product matrix ``[w]_×`` of a 3-vector."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def cayley(w: FloatArray) -> FloatArray:
    """Cayley rotation ``I + 2/(1 + w·w) (W + W²)`` of a 3-vector ``w``, shape (3, 3)."""
    big_w = skew(w)
    return np.eye(3) + (2.0 / (1.0 + w @ w)) * (big_w + big_w @ big_w)


def frame_from_axes(first: FloatArray, second: FloatArray | None = None) -> FloatArray:
    """A rotation with columns ``(n, a, n × a)`` from ``n = first`` and ``a ≈ second``
    (orthogonalised; any perpendicular if ``second`` is None or parallel to ``first``)."""
    n = first / np.linalg.norm(first)
    if second is not None:
        a = second - (second @ n) * n
        na = np.linalg.norm(a)
    if second is None or na < 1e-12:
        helper = np.zeros(3)
        helper[int(np.argmin(np.abs(n)))] = 1.0
        a = helper - (helper @ n) * n
        na = np.linalg.norm(a)
    a = a / na
    return np.column_stack([n, a, np.cross(n, a)])


def any_perpendicular(a: FloatArray) -> FloatArray:
    """A unit vector perpendicular to ``a`` (3,)."""
    return frame_from_axes(a)[:, 1]


def perpendicular_foot(point: FloatArray, axis: FloatArray) -> FloatArray:
    """Foot of the perpendicular from the origin onto the line ``point + t·axis`` (unit axis)."""
    return point - (point @ axis) * axis
