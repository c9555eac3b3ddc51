r"""The torus kind: ``θ = (c, ω_n, ω_b, R, r)`` (numpy only).

The distance ``√((√(|p−c|² − h²) − R)² + h²) − r`` with ``h = (p−c)·a``; the axis is ``a`` and
a spin about it is a gauge freedom. The torus is written with its centre and radii directly:
it does not degrade gracefully as ``R → ∞`` (a known gap).

Automatic starts need no guess. Given the torus *axis line*, the fit is a circle fit in the
meridian half-plane ``(ρ, h)`` (distance from and height along the axis): the torus distance
*is* the distance to the tube's circle there, so an algebraic (Kåsa) circle in ``(ρ, h)``
gives ``R``, the centre's height and ``r`` at once (exact on noise-free points). Candidate
axis lines come from two families:

* **axis-direction search** — each direction ``a`` of the principal directions, their
  diagonals and a Fibonacci lattice (in the principal frame), with the axis through the
  Kåsa centre of the points projected along ``a`` (right for rings and long bends: the
  projection is an annulus around the axis);
* **bend search** — from the best cylinder (the tube seen as straight: its axis ``t``, radius
  ``r``), the torus axis is ``t × m`` through ``p0 + λ r m`` for bend directions ``m ⟂ t``
  around the tube and ratios ``λ = R/r`` (right for short bends, where the projection of the
  points along the true axis is a short arc of an annulus).

The fitter screens all of them (a few damped Gauss–Newton steps on every start at once) and
refines the best few: :mod:`tactile_opt.fitting.nls`.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.cylinder import Cylinder
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.geometry.torus import Torus
from tactile_opt.kinds.algebraic import circle_algebraic, search_directions, section_coordinates
from tactile_opt.kinds.base import Mesh, PrimitiveKind, Start, StartContext
from tactile_opt.kinds.frames import LocalFrame, any_perpendicular, frame_from_axes

__all__ = ["BEND_DIRECTIONS", "BEND_RATIOS", "KIND", "N_LATTICE", "TorusKind", "meridian_start"]

#: Fibonacci-lattice directions of the axis search (besides the 9 principal ones).
N_LATTICE = 60
#: Bend search: directions around the tube, and ratios ``R / r`` of the axis distance.
BEND_DIRECTIONS = 12
BEND_RATIOS = (1.2, 1.6, 2.2, 3.0, 4.5, 7.0, 12.0)


def meridian_start(
    points: FloatArray, weights: FloatArray, through: FloatArray, axis: FloatArray
) -> Start | None:
    """The torus start (local) with axis line ``through + t·axis`` (unit ``axis``): a Kåsa
    circle of the points in the meridian half-plane ``(ρ, h)``; None unless ``0 < r < R``."""
    q = points - through
    h = q @ axis
    rho = np.sqrt(np.maximum(np.sum(q * q, axis=1) - h * h, 0.0))
    circ = circle_algebraic(np.column_stack([rho, h]), weights)
    if circ is None:
        return None
    (big, height), small = circ
    if not (np.isfinite(big) and 0.0 < small < big):
        return None
    centre = through + height * axis
    theta = np.array([*centre, 0.0, 0.0, big, small])
    return theta, frame_from_axes(any_perpendicular(axis), axis)


def _direction_starts(points: FloatArray, weights: FloatArray) -> list[Start]:
    starts = []
    for axis in search_directions(points, weights, N_LATTICE):
        uv, _, basis = section_coordinates(points, axis)
        circ = circle_algebraic(uv, weights)
        if circ is None:
            continue
        through = circ[0][0] * basis[:, 1] + circ[0][1] * basis[:, 2]
        start = meridian_start(points, weights, through, axis)
        if start is not None:
            starts.append(start)
    return starts


def _bend_starts(
    points: FloatArray, weights: FloatArray, p0: FloatArray, t: FloatArray, r: float
) -> list[Start]:
    """Bend-search starts around the straight tube of axis ``p0 + s·t`` and radius ``r``."""
    p0 = p0 + (weights @ ((points - p0) @ t)) / np.sum(weights) * t  # mid-patch along the tube
    basis = frame_from_axes(t)
    starts = []
    for k in range(BEND_DIRECTIONS):
        phi = 2.0 * np.pi * k / BEND_DIRECTIONS
        m = np.cos(phi) * basis[:, 1] + np.sin(phi) * basis[:, 2]
        axis = np.cross(t, m)
        for ratio in BEND_RATIOS:
            start = meridian_start(points, weights, p0 + ratio * r * m, axis)
            if start is not None:
                starts.append(start)
    return starts


class TorusKind(PrimitiveKind):
    """Ring torus (``0 < r < R``): centre, axis ``a`` (a spin about it is a gauge), radii."""

    name = "torus"
    primitive_type = Torus
    param_names = ("cx", "cy", "cz", "omega_n", "omega_b", "major_radius", "minor_radius")
    omega_mask = (True, False, True)
    omega_start = 3
    dimension_index: ClassVar[dict[str, int]] = {"major_radius": 6, "minor_radius": 7}
    refined = 4

    def to_minimal(self, primitive: Primitive, frame: LocalFrame) -> Start:
        assert isinstance(primitive, Torus)
        s = frame.scale
        theta = np.zeros(7)
        theta[:3] = (primitive.center - frame.origin) / s
        theta[5], theta[6] = primitive.major_radius / s, primitive.minor_radius / s
        return theta, frame_from_axes(any_perpendicular(primitive.axis), primitive.axis)

    def from_minimal(self, theta: FloatArray, rot: FloatArray, frame: LocalFrame) -> Torus:
        s = frame.scale
        return Torus(frame.origin + s * theta[:3], rot[:, 1], s * theta[5], s * theta[6])

    def distance(self, ca: Any, theta: Any, rot: Any, pts: Any) -> Any:
        a = rot[:, 1]
        q = pts - ca.SX.ones(pts.shape[0], 1) @ theta[0:3].T
        h = q @ a
        rho = ca.sqrt(ca.fmax(ca.sum2(q * q) - h * h, 1e-300))
        return ca.sqrt((rho - theta[5]) ** 2 + h * h) - theta[6]

    def starts(self, ctx: StartContext) -> list[Start]:
        """Axis-direction and bend searches (module docstring)."""
        starts = _direction_starts(ctx.local, ctx.weights)
        cyl = ctx.prefit("cylinder")
        if cyl is not None:
            assert isinstance(cyl, Cylinder)
            p0 = ctx.frame.to_local(cyl.point[None])[0]
            r = cyl.radius / ctx.frame.scale
            starts += _bend_starts(ctx.local, ctx.weights, p0, cyl.axis, r)
        return starts

    def mesh(self, primitive: Primitive, support: FloatArray, margin: float, n: int) -> Mesh | None:
        assert isinstance(primitive, Torus)
        e1, e2 = orthonormal_frame(primitive.axis)
        uu, vv = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, 2 * np.pi, n // 2))
        rad = primitive.major_radius + primitive.minor_radius * np.cos(vv)
        pts = (
            primitive.center
            + (rad * np.cos(uu))[..., None] * e1
            + (rad * np.sin(uu))[..., None] * e2
            + (primitive.minor_radius * np.sin(vv))[..., None] * primitive.axis
        )
        return pts[..., 0], pts[..., 1], pts[..., 2]


KIND = TorusKind()
