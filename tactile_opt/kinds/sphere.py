"""The sphere kind: ``θ = (ρ, ω_a, ω_b, κ)`` in the nearest-point form (numpy only)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.geometry.sphere import Sphere
from tactile_opt.kinds.algebraic import sphere_algebraic
from tactile_opt.kinds.base import Mesh, PrimitiveKind, Start, StartContext
from tactile_opt.kinds.frames import LocalFrame, frame_from_axes
from tactile_opt.kinds.nearest_point import (
    centre_and_radius,
    faithful,
    flat_note,
    nearest_point_start,
    plane_start,
)
from tactile_opt.kinds.patches import random_pose

__all__ = ["KIND", "SphereKind"]


class SphereKind(PrimitiveKind):
    """Sphere: nearest point ``ρ n`` and curvature ``κ``; a spin about ``n`` is a gauge
    freedom. Distance ``2f / (1 + √(1 + 2κf))``, ``f = κ|q|²/2 − q·n``."""

    name = "sphere"
    primitive_type = Sphere
    param_names = ("rho", "omega_a", "omega_b", "kappa")
    omega_mask = (False, True, True)
    omega_start = 1
    dimension_index: ClassVar[dict[str, int]] = {"radius": 3}
    curvature_index = 3

    def to_minimal(self, primitive: Primitive, frame: LocalFrame) -> Start:
        assert isinstance(primitive, Sphere)
        c = (primitive.center - frame.origin) / frame.scale
        r = primitive.radius / frame.scale
        nc = np.linalg.norm(c)
        n = c / nc if nc > 1e-12 else np.array([0.0, 0.0, 1.0])
        return np.array([nc - r, 0.0, 0.0, 1.0 / r]), frame_from_axes(n)

    def from_minimal(self, theta: FloatArray, rot: FloatArray, frame: LocalFrame) -> Sphere:
        _, _, centre, radius = centre_and_radius(theta, rot, 3)
        return Sphere(frame.origin + frame.scale * centre, frame.scale * radius)

    def distance(self, ca: Any, theta: Any, rot: Any, pts: Any) -> Any:
        n = rot[:, 0]
        q = pts - ca.SX.ones(pts.shape[0], 1) @ (theta[0] * n).T
        kappa = theta[3]
        return faithful(ca, kappa, 0.5 * kappa * ca.sum2(q * q) - q @ n)

    def starts(self, ctx: StartContext) -> list[Start]:
        """The algebraic (Kåsa) sphere, and the PCA plane as a ``κ = 0`` start: the
        nearest-point parameterisation lets the solver grow curvature from a flat start."""
        starts = [plane_start(ctx.local, ctx.weights, 4)]
        alg = sphere_algebraic(ctx.local, ctx.weights)
        if alg is not None:
            (rho, kappa), r0 = nearest_point_start(alg[0], alg[1], None)
            starts.insert(0, (np.array([rho, 0.0, 0.0, kappa]), r0))
        return starts

    def notes(self, theta: FloatArray) -> list[str]:
        return flat_note(theta, 3)

    def random_patch(self, rng: np.random.Generator, n: int) -> tuple[Sphere, FloatArray]:
        """Radius U(0.05, 0.2) m, a cap of half-angle U(25°, 90°)."""
        rot, shift = random_pose(rng)
        prim = Sphere([0.0, 0.0, 0.0], rng.uniform(0.05, 0.2)).transformed(rot, shift)
        cap = np.radians(rng.uniform(25.0, 90.0))
        return prim, prim.sample(rng, n, direction=rot[:, 2], cap_angle=cap)

    def mesh(self, primitive: Primitive, support: FloatArray, margin: float, n: int) -> Mesh | None:
        """The cap of the sphere that the support points span (plus ``margin``)."""
        assert isinstance(primitive, Sphere)
        c = primitive.center
        d = support - c if len(support) else np.array([[0.0, 0.0, -1.0]])
        mean = d.mean(axis=0)
        norm = np.linalg.norm(mean)
        axis = mean / norm if norm > 0 else np.array([0.0, 0.0, -1.0])
        cosang = (d / np.linalg.norm(d, axis=1, keepdims=True)) @ axis
        cap = min(np.pi, float(np.arccos(np.clip(cosang.min(), -1, 1))) + margin / primitive.radius)
        u, v = orthonormal_frame(axis)
        th, ph = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, cap, max(4, n // 2)))
        dirs = (
            np.cos(ph)[..., None] * axis
            + (np.sin(ph) * np.cos(th))[..., None] * u
            + (np.sin(ph) * np.sin(th))[..., None] * v
        )
        pts = c + primitive.radius * dirs
        return pts[..., 0], pts[..., 1], pts[..., 2]


KIND = SphereKind()
