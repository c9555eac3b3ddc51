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
from tactile_opt.kinds.algebraic import (
    axis_frames,
    circles_algebraic,
    circles_geometric,
    search_directions,
)
from tactile_opt.kinds.base import Mesh, PrimitiveKind, Start, StartContext
from tactile_opt.kinds.frames import LocalFrame, any_perpendicular, frame_from_axes
from tactile_opt.kinds.patches import random_pose

__all__ = ["BEND_DIRECTIONS", "BEND_RATIOS", "KIND", "N_LATTICE", "TorusKind", "meridian_starts"]

#: Fibonacci-lattice directions of the axis search (besides the 9 principal ones).
N_LATTICE = 60
#: Bend search: directions around the tube, and ratios ``R / r`` of the axis distance.
BEND_DIRECTIONS = 12
BEND_RATIOS = (1.2, 1.6, 2.2, 3.0, 4.5, 7.0, 12.0)


def _meridian(
    points: FloatArray, weights: FloatArray, through: FloatArray, axes: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """For D axis lines ``through + t·axes``: the minimal vectors (D, 7), reference rotations
    (D, 3, 3) and costs (D,) of their meridian-circle tori (cost inf unless ``0 < r < R``)."""
    frames = axis_frames(axes)
    a = frames[:, :, 1]
    q = points[None, :, :] - through[:, None, :]
    h = np.einsum("dnk,dk->dn", q, a)
    rho = np.sqrt(np.maximum(np.sum(q * q, axis=2) - h * h, 0.0))
    centres, small, ok = circles_algebraic(np.stack([rho, h], axis=2), weights)
    big, height = centres[:, 0], centres[:, 1]
    ok &= np.isfinite(big) & (small > 0) & (small < big)
    d = np.hypot(rho - big[:, None], h - height[:, None]) - small[:, None]
    cost = np.where(ok, (d * d) @ weights, np.inf)
    theta = np.column_stack([through + height[:, None] * a, np.zeros((len(a), 2)), big, small])
    return theta, frames, cost


def meridian_starts(
    points: FloatArray, weights: FloatArray, through: FloatArray, axes: FloatArray
) -> list[Start]:
    """Torus starts (local) for D axis lines ``through + t·axes`` (each (D, 3), unit axes):
    a Kåsa circle of the points in each meridian half-plane ``(ρ, h)``; only those with
    ``0 < r < R``."""
    theta, frames, cost = _meridian(points, weights, through, axes)
    return [(theta[i], frames[i]) for i in np.flatnonzero(np.isfinite(cost))]


def _axis_tori(
    points: FloatArray, weights: FloatArray, axes: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Meridian tori of axis directions (D, 3) through the centres of the geometric circles
    of the points projected along them: ``(theta, frames, cost, axes)``."""
    frames = axis_frames(axes)
    uv = np.einsum("nk,dkj->dnj", points, frames[:, :, [0, 2]])
    centres, _, ok = circles_geometric(uv, weights)
    through = centres[:, :1] * frames[:, :, 0] + centres[:, 1:] * frames[:, :, 2]
    theta, rot, cost = _meridian(points, weights, through[ok], frames[ok, :, 1])
    return theta, rot, cost, frames[ok, :, 1]


def _direction_starts(points: FloatArray, weights: FloatArray) -> list[Start]:
    theta, frames, cost, _ = _axis_tori(
        points, weights, search_directions(points, weights, N_LATTICE)
    )
    return [(theta[i], frames[i]) for i in np.flatnonzero(np.isfinite(cost))]


def _bend_starts(
    points: FloatArray, weights: FloatArray, p0: FloatArray, t: FloatArray, r: float
) -> list[Start]:
    """Bend-search starts around the straight tube of axis ``p0 + s·t`` and radius ``r``."""
    p0 = p0 + (weights @ ((points - p0) @ t)) / np.sum(weights) * t  # mid-patch along the tube
    basis = frame_from_axes(t)
    phi = 2.0 * np.pi * np.arange(BEND_DIRECTIONS) / BEND_DIRECTIONS
    m = np.cos(phi)[:, None] * basis[:, 1] + np.sin(phi)[:, None] * basis[:, 2]
    ratios = np.asarray(BEND_RATIOS)
    through = p0 + (ratios[None, :, None] * r * m[:, None, :]).reshape(-1, 3)
    axes = np.repeat(np.cross(t, m), len(ratios), axis=0)
    return meridian_starts(points, weights, through, axes)


class TorusKind(PrimitiveKind):
    """Ring torus (``0 < r < R``): centre, axis ``a`` (a spin about it is a gauge), radii."""

    name = "torus"
    primitive_type = Torus
    param_names = ("cx", "cy", "cz", "omega_n", "omega_b", "major_radius", "minor_radius")
    omega_mask = (True, False, True)
    omega_start = 3
    dimension_index: ClassVar[dict[str, int]] = {"major_radius": 6, "minor_radius": 7}
    refined = 4
    #: A closed ring's shortlist can hold one basin four times (its optimum once ranked 20th).
    widened = 60
    #: Every start is screened: on short bends the right axis line often starts among the
    #: costliest and only a few Gauss–Newton steps reveal it.
    screened = 256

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

    def random_patch(self, rng: np.random.Generator, n: int) -> tuple[Torus, FloatArray]:
        """Tube radius r ~ U(0.04, 0.15) m, R = r·U(1.3, 5); a bend of U(30°, 360°) and a
        tube arc of U(90°, 360°), both from random start angles."""
        small = rng.uniform(0.04, 0.15)
        prim = Torus([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], small * rng.uniform(1.3, 5.0), small)
        prim = prim.transformed(*random_pose(rng))
        bend, tube = np.radians(rng.uniform(30, 360)), np.radians(rng.uniform(90, 360))
        u0, v0 = rng.uniform(0, 2 * np.pi, 2)
        pts = prim.sample(rng, n, major_range=(u0, u0 + bend), minor_range=(v0, v0 + tube))
        return prim, pts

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
