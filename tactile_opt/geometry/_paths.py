"""One-parameter probe paths (straight rays and circular arcs) used by CSG casting (numpy only).

A path maps a parameter ``s`` per row to a point: ``t`` [m] along a ray, or the angle ``θ``
[rad] along an arc. Casting only needs four operations, so the CSG event walk and the
perturbed-wall root finder are written once for both kinds of path:

* ``point(rows, s)`` — points of the rows ``rows`` at parameters ``s`` (both (P,)), (P, 3);
* ``velocity(rows, s)`` — ``d point / d s``, (P, 3);
* ``speed`` — arc length per unit parameter, (N,) (1 for rays, the radius for arcs);
* ``primitive_roots(primitive)`` — every exact crossing with an exact primitive, (N, M),
  NaN-padded (the whole line for rays, one full turn ``[0, 2π)`` for arcs).
"""

from __future__ import annotations

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.primitive import Primitive


class RayBundle:
    """Rays ``origin + t·direction`` with unit ``direction``, ``t`` in metres."""

    def __init__(self, origins: FloatArray, directions: FloatArray) -> None:
        self.origins = np.ascontiguousarray(origins, dtype=float)
        self.directions = np.ascontiguousarray(directions, dtype=float)
        self.n = self.origins.shape[0]
        self.speed = np.ones(self.n)

    def point(self, rows: np.ndarray, s: FloatArray) -> FloatArray:
        return self.origins[rows] + s[:, None] * self.directions[rows]

    def velocity(self, rows: np.ndarray, s: FloatArray) -> FloatArray:
        return self.directions[rows]

    def points(self, s: FloatArray) -> FloatArray:
        """Points at a (N, J) grid of parameters, shape (N, J, 3)."""
        return self.origins[:, None, :] + s[:, :, None] * self.directions[:, None, :]

    def primitive_roots(self, primitive: Primitive) -> FloatArray:
        return primitive._ray_roots(self.origins, self.directions)


class ArcBundle:
    """Circles ``m + r (cos θ e1 + sin θ e2)``: the start rotated right-handedly about an axis.

    ``m`` is the foot of the start point on the rotation axis, ``r`` its distance from the
    axis, ``e1`` the unit vector from ``m`` to the start and ``e2 = axis × e1``.
    """

    def __init__(
        self, centers: FloatArray, e1: FloatArray, e2: FloatArray, radius: FloatArray
    ) -> None:
        self.centers = np.ascontiguousarray(centers, dtype=float)
        self.e1 = np.ascontiguousarray(e1, dtype=float)
        self.e2 = np.ascontiguousarray(e2, dtype=float)
        self.radius = np.asarray(radius, dtype=float)
        self.n = self.centers.shape[0]
        self.speed = self.radius

    def point(self, rows: np.ndarray, s: FloatArray) -> FloatArray:
        r = self.radius[rows][:, None]
        return self.centers[rows] + r * (
            np.cos(s)[:, None] * self.e1[rows] + np.sin(s)[:, None] * self.e2[rows]
        )

    def velocity(self, rows: np.ndarray, s: FloatArray) -> FloatArray:
        r = self.radius[rows][:, None]
        return r * (-np.sin(s)[:, None] * self.e1[rows] + np.cos(s)[:, None] * self.e2[rows])

    def points(self, s: FloatArray) -> FloatArray:
        """Points at a (N, J) grid of angles, shape (N, J, 3)."""
        r = self.radius[:, None, None]
        return self.centers[:, None, :] + r * (
            np.cos(s)[:, :, None] * self.e1[:, None, :]
            + np.sin(s)[:, :, None] * self.e2[:, None, :]
        )

    def primitive_roots(self, primitive: Primitive) -> FloatArray:
        from tactile_opt.geometry.arcs import circle_roots

        return circle_roots(primitive, self.centers, self.e1, self.e2, self.radius)
