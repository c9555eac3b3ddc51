r"""The cone kind: ``θ = (ρ, ω_n, ω_a, ω_b, κ, ψ)`` (numpy only).

The cylinder's nearest-point form opened by the half-angle ``ψ``: the signed distance is
``cos ψ · D_cyl − sin ψ · (q·a)``, regular at ``ψ = 0`` (a cylinder) and at ``κ = 0``.

Automatic starts need no guess: the best cylinder opened by ``0, ±ψ0``, and an *axis-direction
search* — for each candidate direction ``a`` (principal directions, their diagonals and a
Fibonacci lattice in the principal frame) the cone with that axis direction is linear in the
points' section coordinates ``(u, v)`` and height ``h``:

.. math:: u^2 + v^2 = 2c_u u + 2c_v v + K h^2 − 2L h + C,\quad K = \tan^2α,\; L = K h_0,

so one weighted linear least-squares solve per direction gives its apex ``(c_u, c_v, h_0)``
and half-angle (exact on noise-free points once the direction is right).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry.cone import Cone
from tactile_opt.geometry.cylinder import Cylinder
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.kinds.algebraic import axis_frames, circles_algebraic, search_directions
from tactile_opt.kinds.base import Mesh, PrimitiveKind, Start, StartContext
from tactile_opt.kinds.cylinder import KIND as CYLINDER
from tactile_opt.kinds.cylinder import cylinder_distance
from tactile_opt.kinds.frames import LocalFrame, any_perpendicular, frame_from_axes
from tactile_opt.kinds.frames import perpendicular_foot as foot
from tactile_opt.kinds.meshes import axial_mesh, height_range
from tactile_opt.kinds.nearest_point import MIN_HALF_ANGLE, centre_and_radius, flat_note
from tactile_opt.kinds.patches import random_pose

__all__ = ["CONE_PSI0", "KIND", "N_LATTICE", "ConeKind", "cones_for_directions", "meridian_cones"]

#: Initial cone half-angles tried either side of the cylinder [rad].
CONE_PSI0 = 0.25
#: Fibonacci-lattice directions of the axis search (besides the 9 principal ones).
N_LATTICE = 40
#: Largest half-angle a start may have [rad] (a flatter "cone" is a plane).
MAX_START_ANGLE = np.radians(80.0)


def cones_for_directions(
    points: FloatArray, weights: FloatArray, axes: FloatArray
) -> list[tuple[FloatArray, FloatArray, float]]:
    """The algebraic cones of local points with axis directions ``axes`` (D, 3) (module
    docstring), as ``(apex (3,), opening axis (3,), half-angle [rad])`` for the directions
    that give a real cone."""
    frames = axis_frames(axes)
    a = frames[:, :, 1]
    uv = np.einsum("nk,dkj->dnj", points, frames[:, :, [0, 2]])
    h = a @ points.T  # (D, N)
    lhs = np.concatenate(
        [2.0 * uv, (h * h)[..., None], -2.0 * h[..., None], np.ones((*h.shape, 1))], axis=2
    )
    rhs = np.sum(uv * uv, axis=2)
    normal = np.einsum("dni,n,dnj->dij", lhs, weights, lhs)
    ok = np.linalg.cond(normal) < 1e12
    normal[~ok] = np.eye(5)
    sol = np.linalg.solve(normal, np.einsum("dni,n,dn->di", lhs, weights, rhs)[:, :, None])[..., 0]
    k2 = sol[:, 2]
    ok &= np.isfinite(k2) & (k2 > 0)
    h0 = sol[:, 3] / np.where(ok, k2, 1.0)
    alpha = np.arctan(np.sqrt(np.where(ok, k2, 0.0)))
    ok &= (alpha > MIN_HALF_ANGLE) & (alpha < MAX_START_ANGLE)
    apex = sol[:, :1] * frames[:, :, 0] + sol[:, 1:2] * frames[:, :, 2] + h0[:, None] * a
    sign = np.where(np.einsum("n,dn->d", weights, h - h0[:, None]) >= 0, 1.0, -1.0)
    return [(apex[i], sign[i] * a[i], float(alpha[i])) for i in np.flatnonzero(ok)]


def meridian_cones(
    points: FloatArray, weights: FloatArray, through: FloatArray, axes: FloatArray
) -> list[tuple[FloatArray, FloatArray, float]]:
    """Cones (local) for D axis lines ``through + t·axes`` (each (D, 3), unit axes): the
    meridian section of a cone is the line ``ρ = (h − h0) tan α``, fitted by weighted linear
    least squares to the points' distance ``ρ`` from and height ``h`` along each axis line."""
    q = points[None, :, :] - through[:, None, :]
    h = np.einsum("dnk,dk->dn", q, axes)
    rho = np.sqrt(np.maximum(np.sum(q * q, axis=2) - h * h, 0.0))
    w = weights / np.sum(weights)
    hm, rm = h @ w, rho @ w
    var = ((h - hm[:, None]) ** 2) @ w
    slope = (((h - hm[:, None]) * (rho - rm[:, None])) @ w) / np.where(var > 0, var, 1.0)
    alpha = np.arctan(np.abs(slope))
    ok = (var > 0) & (alpha > MIN_HALF_ANGLE) & (alpha < MAX_START_ANGLE)
    h0 = hm - rm / np.where(ok, slope, 1.0)
    apex = through + h0[:, None] * axes
    opening = np.sign(slope)[:, None] * axes
    return [(apex[i], opening[i], float(alpha[i])) for i in np.flatnonzero(ok)]


class ConeKind(PrimitiveKind):
    """Cone: the cylinder's nearest-point form plus the half-angle ``ψ`` (see the module
    docstring); a cylinder may warm-start it (``ψ = 0``)."""

    name = "cone"
    primitive_type = Cone
    param_names = ("rho", "omega_n", "omega_a", "omega_b", "kappa", "psi")
    omega_mask = (True, True, True)
    omega_start = 1
    dimension_index: ClassVar[dict[str, int]] = {"half_angle": 6}
    warm_from = ("cylinder",)
    limits = ("cylinder",)
    refined = 4
    curvature_index = 4

    def to_minimal(self, primitive: Primitive, frame: LocalFrame) -> Start:
        if isinstance(primitive, Cylinder):
            theta, r0 = CYLINDER.to_minimal(primitive, frame)
            return np.append(theta, 0.0), r0
        assert isinstance(primitive, Cone)
        a = primitive.axis
        apex = (primitive.apex - frame.origin) / frame.scale
        c = foot(apex, a)
        height = float((c - apex) @ a)
        if height <= 0:  # origin behind the apex: use the foot at the apex height + 1
            c, height = apex + a, 1.0
        r = height * np.tan(primitive.half_angle)
        nc = np.linalg.norm(c)
        n = c / nc if nc > 1e-12 else any_perpendicular(a)
        rho = (nc - r) if nc > 1e-12 else -r
        theta = np.array([rho, 0.0, 0.0, 0.0, 1.0 / r, primitive.half_angle])
        return theta, frame_from_axes(n, a)

    def from_minimal(self, theta: FloatArray, rot: FloatArray, frame: LocalFrame) -> Cone:
        _, k, centre, radius = centre_and_radius(theta, rot, 4)
        psi = float(theta[5])
        opening = np.sign(k) * (np.sign(psi) or 1.0) * rot[:, 1]
        alpha = min(max(abs(psi), MIN_HALF_ANGLE), 0.5 * np.pi - 1e-9)
        apex = centre - (radius / np.tan(alpha)) * opening
        return Cone(frame.origin + frame.scale * apex, opening, alpha)

    def distance(self, ca: Any, theta: Any, rot: Any, pts: Any) -> Any:
        d_cyl, qa = cylinder_distance(ca, theta, rot, pts)
        psi = theta[5]
        return ca.cos(psi) * d_cyl - ca.sin(psi) * qa

    def starts(self, ctx: StartContext) -> list[Start]:
        """The best cylinder opened by ``0, ±CONE_PSI0``, then one algebraic cone per searched
        axis direction (module docstring)."""
        starts: list[Start] = []
        cyl = ctx.prefit("cylinder")
        if cyl is not None:
            theta_c, r0_c = CYLINDER.to_minimal(cyl, ctx.frame)
            starts += [(np.append(theta_c, psi), r0_c) for psi in (0.0, CONE_PSI0, -CONE_PSI0)]
        pts, w = ctx.local, ctx.weights
        axes = search_directions(pts, w, N_LATTICE)
        frames = axis_frames(axes)
        uv = np.einsum("nk,dkj->dnj", pts, frames[:, :, [0, 2]])
        centres, _, ok = circles_algebraic(uv, w)
        through = centres[:, :1] * frames[:, :, 0] + centres[:, 1:] * frames[:, :, 2]
        cones = cones_for_directions(pts, w, axes)
        cones += meridian_cones(pts, w, through[ok], axes[ok])
        if cyl is not None:
            foot = ctx.frame.to_local(cyl.point[None])  # type: ignore[attr-defined]
            cones += meridian_cones(pts, w, foot, cyl.axis[None])  # type: ignore[attr-defined]
        for apex, opening, alpha in cones:
            try:
                cone = Cone(ctx.frame.to_world(apex[None])[0], opening, alpha)
                starts.append(self.to_minimal(cone, ctx.frame))
            except InvalidInputError:
                continue
        return starts

    def notes(self, theta: FloatArray) -> list[str]:
        notes = flat_note(theta, 4)
        if abs(theta[5]) < 1e-9:
            notes.append("half-angle ~ 0: the cone is a cylinder (apex clamped)")
        return notes

    def random_patch(self, rng: np.random.Generator, n: int) -> tuple[Cone, FloatArray]:
        """Half-angle U(5°, 60°), slant distances from U(0.02, 0.3) m over U(0.05, 0.3) m,
        an azimuth range of U(60°, 360°)."""
        prim = Cone([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], np.radians(rng.uniform(5.0, 60.0)))
        prim = prim.transformed(*random_pose(rng))
        s0 = rng.uniform(0.02, 0.3)
        s1 = s0 + rng.uniform(0.05, 0.3)
        start, arc = rng.uniform(0, 2 * np.pi), np.radians(rng.uniform(60, 360))
        return prim, prim.sample(rng, n, slant_range=(s0, s1), angle_range=(start, start + arc))

    def mesh(self, primitive: Primitive, support: FloatArray, margin: float, n: int) -> Mesh | None:
        assert isinstance(primitive, Cone)
        lo, hi = height_range(support, primitive.apex, primitive.axis, margin)
        tan = np.tan(primitive.half_angle)
        return axial_mesh(
            primitive.apex,
            primitive.axis,
            (max(lo, 1e-6), hi),
            lambda t, h: (h * tan * np.cos(t), h * tan * np.sin(t)),
            n,
        )


KIND = ConeKind()
