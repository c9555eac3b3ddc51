"""The plane kind: ``θ = (ρ, ω_a, ω_b)``, distance ``p·n − ρ`` (numpy only)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.frames import axis_angle, orthonormal_frame
from tactile_opt.geometry.plane import Plane
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.kinds.algebraic import pca
from tactile_opt.kinds.base import Mesh, PrimitiveKind, Start, StartContext
from tactile_opt.kinds.frames import LocalFrame, frame_from_axes
from tactile_opt.kinds.patches import random_pose

__all__ = ["KIND", "PlaneKind"]


class PlaneKind(PrimitiveKind):
    """Plane: the nearest point ``ρ n`` of the plane to the local origin; a spin about ``n``
    is a gauge freedom. Identified when its normal is within ``tolerance`` **radians**."""

    name = "plane"
    primitive_type = Plane
    param_names = ("rho", "omega_a", "omega_b")
    omega_mask = (False, True, True)
    omega_start = 1
    min_rank = 2
    dimension_index: ClassVar[dict[str, int]] = {}

    def to_minimal(self, primitive: Primitive, frame: LocalFrame) -> Start:
        assert isinstance(primitive, Plane)
        n = primitive.normal
        theta = np.array([((primitive.point - frame.origin) / frame.scale) @ n, 0.0, 0.0])
        return theta, frame_from_axes(n)

    def from_minimal(self, theta: FloatArray, rot: FloatArray, frame: LocalFrame) -> Plane:
        n = rot[:, 0]
        return Plane(frame.origin + frame.scale * theta[0] * n, n)

    def distance(self, ca: Any, theta: Any, rot: Any, pts: Any) -> Any:
        return pts @ rot[:, 0] - theta[0]

    def starts(self, ctx: StartContext) -> list[Start]:
        """The PCA plane (the exact orthogonal least-squares plane)."""
        m, _, e = pca(ctx.local, ctx.weights)
        n = e[:, 2]
        return [(np.array([m @ n, 0.0, 0.0]), frame_from_axes(n))]

    def dimension_errors(self, fitted: Primitive, truth: Primitive) -> dict[str, float]:
        """``{"normal": angle [rad]}`` (sign-free)."""
        assert isinstance(fitted, Plane) and isinstance(truth, Plane)
        return {"normal": axis_angle(fitted.normal, truth.normal)}

    def random_patch(self, rng: np.random.Generator, n: int) -> tuple[Plane, FloatArray]:
        """A disc of radius U(0.05, 0.2) m."""
        prim = Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]).transformed(*random_pose(rng))
        return prim, prim.sample(rng, n, radius=rng.uniform(0.05, 0.2))

    def mesh(self, primitive: Primitive, support: FloatArray, margin: float, n: int) -> Mesh | None:
        assert isinstance(primitive, Plane)
        if not len(support):
            return None
        u, v = orthonormal_frame(primitive.normal)
        nrm = primitive.normal
        foot = support - ((support - primitive.point) @ nrm)[:, None] * nrm
        mid = foot.mean(0)
        cu, cv = (foot - mid) @ u, (foot - mid) @ v
        gu, gv = np.meshgrid(
            np.linspace(cu.min() - margin, cu.max() + margin, 6),
            np.linspace(cv.min() - margin, cv.max() + margin, 6),
        )
        pts = mid + gu[..., None] * u + gv[..., None] * v
        return pts[..., 0], pts[..., 1], pts[..., 2]


KIND = PlaneKind()
