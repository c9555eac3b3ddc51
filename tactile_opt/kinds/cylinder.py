"""The cylinder kind: ``θ = (ρ, ω_n, ω_a, ω_b, κ)`` in the nearest-point form (numpy only)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.cylinder import Cylinder
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.kinds.algebraic import AXIS_SEARCH, circle_algebraic, pca
from tactile_opt.kinds.base import Mesh, PrimitiveKind, Start, StartContext
from tactile_opt.kinds.frames import LocalFrame, any_perpendicular, frame_from_axes
from tactile_opt.kinds.frames import perpendicular_foot as foot
from tactile_opt.kinds.meshes import axial_mesh, height_range
from tactile_opt.kinds.nearest_point import (
    centre_and_radius,
    faithful,
    flat_note,
    nearest_point_start,
)
from tactile_opt.kinds.patches import random_pose

__all__ = ["KIND", "CylinderKind", "cylinder_distance", "nearest_point_of_line"]


def cylinder_distance(ca: Any, theta: Any, rot: Any, pts: Any) -> Any:
    """The nearest-point cylinder distance (B, 1), ``θ[4] = κ``, axis ``a = rot[:, 1]``;
    also returns the axial coordinate ``q·a`` (the cone needs it)."""
    n, a = rot[:, 0], rot[:, 1]
    q = pts - ca.SX.ones(pts.shape[0], 1) @ (theta[0] * n).T
    qa = q @ a
    kappa = theta[4]
    return faithful(ca, kappa, 0.5 * kappa * (ca.sum2(q * q) - qa * qa) - q @ n), qa


def nearest_point_of_line(
    point: FloatArray, axis: FloatArray, radius: float, frame: LocalFrame
) -> tuple[float, float, FloatArray]:
    """``(ρ, κ, R0)`` of the circular section of radius ``radius`` [m] around the line
    ``point + t·axis`` [m] (world), in the local frame."""
    c = foot((point - frame.origin) / frame.scale, axis)
    r = radius / frame.scale
    nc = np.linalg.norm(c)
    n = c / nc if nc > 1e-12 else any_perpendicular(axis)
    rho = (nc - r) if nc > 1e-12 else -r
    return float(rho), 1.0 / r, frame_from_axes(n, axis)


class CylinderKind(PrimitiveKind):
    """Cylinder: nearest point ``ρ n`` of the surface to the local origin, axis ``a``, and
    curvature ``κ`` of the section; distance as for the sphere with ``|q|² → |q|² − (q·a)²``."""

    name = "cylinder"
    primitive_type = Cylinder
    param_names = ("rho", "omega_n", "omega_a", "omega_b", "kappa")
    omega_mask = (True, True, True)
    omega_start = 1
    dimension_index: ClassVar[dict[str, int]] = {"radius": 6}
    curvature_index = 4
    #: The direction search's initial costs rank its nine starts well (32/32 of the partial
    #: arcs of issue 15 reach the optimum): no screening steps.
    screen_iterations = 0

    def to_minimal(self, primitive: Primitive, frame: LocalFrame) -> Start:
        assert isinstance(primitive, Cylinder)
        rho, kappa, r0 = nearest_point_of_line(
            primitive.point, primitive.axis, primitive.radius, frame
        )
        return np.array([rho, 0.0, 0.0, 0.0, kappa]), r0

    def from_minimal(self, theta: FloatArray, rot: FloatArray, frame: LocalFrame) -> Cylinder:
        _, _, centre, radius = centre_and_radius(theta, rot, 4)
        return Cylinder(frame.origin + frame.scale * centre, rot[:, 1], frame.scale * radius)

    def distance(self, ca: Any, theta: Any, rot: Any, pts: Any) -> Any:
        return cylinder_distance(ca, theta, rot, pts)[0]

    def starts(self, ctx: StartContext) -> list[Start]:
        """A *direction search*: on a partial arc the largest principal direction is the axis
        in only a few per cent of cases (the chord spreads the points as much as the axis
        does), so the axis is tried along each principal direction and the diagonals between
        them (:data:`~tactile_opt.kinds.algebraic.AXIS_SEARCH`), each with an algebraic
        circle fit of the points projected along it (a flat start if that fails)."""
        pts, w = ctx.local, ctx.weights
        m, _, e = pca(pts, w)
        starts: list[Start] = []
        for coef in AXIS_SEARCH:
            axis = e @ coef
            basis = frame_from_axes(axis)  # columns: axis, u, v
            u, v = basis[:, 1], basis[:, 2]
            circ = circle_algebraic(np.column_stack([pts @ u, pts @ v]), w)
            if circ is None:
                n = e[:, 2]
                starts.append((np.array([m @ n, 0.0, 0.0, 0.0, 0.0]), frame_from_axes(n, axis)))
                continue
            centre = circ[0][0] * u + circ[0][1] * v
            (rho, kappa), r0 = nearest_point_start(centre, circ[1], axis)
            starts.append((np.array([rho, 0.0, 0.0, 0.0, kappa]), r0))
        return starts

    def notes(self, theta: FloatArray) -> list[str]:
        return flat_note(theta, 4)

    def random_patch(self, rng: np.random.Generator, n: int) -> tuple[Cylinder, FloatArray]:
        """Radius U(0.05, 0.2) m, an arc of U(60°, 360°), height U(0.05, 0.3) m."""
        prim = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], rng.uniform(0.05, 0.2))
        prim = prim.transformed(*random_pose(rng))
        start, arc = rng.uniform(0, 2 * np.pi), np.radians(rng.uniform(60, 360))
        height = 0.5 * rng.uniform(0.05, 0.3)
        pts = prim.sample(rng, n, angle_range=(start, start + arc), height_range=(-height, height))
        return prim, pts

    def mesh(self, primitive: Primitive, support: FloatArray, margin: float, n: int) -> Mesh | None:
        assert isinstance(primitive, Cylinder)
        r = primitive.radius
        heights = height_range(support, primitive.point, primitive.axis, margin)
        return axial_mesh(
            primitive.point, primitive.axis, heights, lambda t, h: (r * np.cos(t), r * np.sin(t)), n
        )


KIND = CylinderKind()
