r"""Minimal, gauge-free parameterisations of the fitted primitives (numpy only).

Every fit works in a *local frame*: points are shifted to an origin ``o`` (the data point
nearest the weighted centroid) and divided by a length ``L`` (their RMS distance from the
centroid), so parameters are O(1). Directions are written as a fixed reference rotation
``R0`` (columns ``n0, a0, b0``) times a Cayley rotation of a small vector ``ω``:

.. math:: R(ω) = R_0\,\Bigl(I + \tfrac{2}{1 + ω·ω}(W + W^2)\Bigr),\quad W = [ω]_×,

with ``n = R e1`` and ``a = R e2``. After every solve ``R0`` is moved to the solution and
``ω`` reset to 0 (a warm start), so ``ω`` never travels far from 0 and has no singularity.

Following Lukács, Marshall & Martin (1998), sphere, cylinder and cone are written through the
surface point ``ρ n`` nearest the origin and the curvature ``κ = 1/r`` of the section there;
the geometric distance is evaluated in a form that stays finite as ``κ → 0`` (the surface
flattens to a plane) and, for the cone, as the half-angle ``ψ → 0`` (a cylinder):

======== ============================== ==================================================
kind     minimal vector θ               signed distance of a local point p, ``q = p − ρn``
======== ============================== ==================================================
plane    ρ, ω_a, ω_b                    ``p·n − ρ``
sphere   ρ, ω_a, ω_b, κ                 ``2f / (1 + √(1 + 2κf))``, ``f = κ|q|²/2 − q·n``
cylinder ρ, ω_n, ω_a, ω_b, κ            same with ``|q|² → |q|² − (q·a)²``
cone     ρ, ω_n, ω_a, ω_b, κ, ψ         ``cos ψ · D_cyl − sin ψ · (q·a)``
torus    c (3), ω_n, ω_b, R, r          ``√((√(|p−c|² − h²) − R)² + h²) − r``, ``h = (p−c)·a``
======== ============================== ==================================================

For the sphere ``ω`` rotates about ``a0`` and ``b0`` only (a spin about ``n`` is a gauge
freedom), for the torus about ``n0`` and ``b0`` (its axis is ``a``). The torus is written with
its centre and radii directly: it does not degrade gracefully as ``R → ∞`` (a known gap).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray, frozen
from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.geometry import Cone, Cylinder, Plane, Primitive, Sphere, Torus

__all__ = [
    "KINDS",
    "KindSpec",
    "LocalFrame",
    "cayley",
    "kind_spec",
    "local_frame",
    "minimal_from_primitive",
    "natural_from_minimal",
    "primitive_from_minimal",
]

#: Curvatures (in local units) smaller than this are treated as flat when a primitive is built.
FLAT_CURVATURE = 1e-9
#: Cone half-angles smaller than this [rad] are treated as a cylinder when a cone is built.
MIN_HALF_ANGLE = 1e-9


@dataclass(frozen=True)
class KindSpec:
    """What a fitter needs to know about a primitive kind.

    Attributes
    ----------
    kind : str
        Registry name.
    param_names : tuple of str
        Names of the minimal parameters, in order.
    omega_mask : tuple of bool
        Which of the three Cayley components ``(ω_n, ω_a, ω_b)`` are free.
    dimension_index : dict
        Index of each :meth:`Primitive.dimensions` entry in ``to_params()``.
    primitive_type : type
        The geometry value type.
    """

    kind: str
    param_names: tuple[str, ...]
    omega_mask: tuple[bool, bool, bool]
    dimension_index: dict[str, int]
    primitive_type: type[Primitive]

    @property
    def dof(self) -> int:
        """Number of minimal parameters (degrees of freedom of the surface)."""
        return len(self.param_names)


KINDS: dict[str, KindSpec] = {
    "plane": KindSpec("plane", ("rho", "omega_a", "omega_b"), (False, True, True), {}, Plane),
    "sphere": KindSpec(
        "sphere",
        ("rho", "omega_a", "omega_b", "kappa"),
        (False, True, True),
        {"radius": 3},
        Sphere,
    ),
    "cylinder": KindSpec(
        "cylinder",
        ("rho", "omega_n", "omega_a", "omega_b", "kappa"),
        (True, True, True),
        {"radius": 6},
        Cylinder,
    ),
    "cone": KindSpec(
        "cone",
        ("rho", "omega_n", "omega_a", "omega_b", "kappa", "psi"),
        (True, True, True),
        {"half_angle": 6},
        Cone,
    ),
    "torus": KindSpec(
        "torus",
        ("cx", "cy", "cz", "omega_n", "omega_b", "major_radius", "minor_radius"),
        (True, False, True),
        {"major_radius": 6, "minor_radius": 7},
        Torus,
    ),
}


def kind_spec(kind: str) -> KindSpec:
    """The :class:`KindSpec` of ``kind``; unknown names raise an error listing the valid ones."""
    try:
        return KINDS[kind]
    except (KeyError, TypeError):
        raise UnknownNameError("fit kind", kind, KINDS) from None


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


def full_omega(spec: KindSpec, theta: FloatArray) -> FloatArray:
    """The three Cayley components of a minimal vector (zeros where the kind has a gauge)."""
    start = 3 if spec.kind == "torus" else 1
    omega = np.zeros(3)
    omega[list(np.flatnonzero(spec.omega_mask))] = theta[start : start + sum(spec.omega_mask)]
    return omega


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


def rotation(spec: KindSpec, theta: FloatArray, r0: FloatArray) -> FloatArray:
    """The rotation ``R0 · C(ω)`` of a minimal vector, shape (3, 3)."""
    return r0 @ cayley(full_omega(spec, theta))


def _nearest(theta: FloatArray, rot: FloatArray) -> tuple[FloatArray, float, FloatArray, float]:
    """For sphere / cylinder / cone: unit ``n``, signed ``κ``, centre ``(ρ + 1/κ) n``, ``|1/κ|``."""
    n = rot[:, 0]
    kappa = float(theta[-1] if len(theta) != 6 else theta[4])
    k = kappa if abs(kappa) > FLAT_CURVATURE else np.copysign(FLAT_CURVATURE, kappa or 1.0)
    return n, k, (theta[0] + 1.0 / k) * n, abs(1.0 / k)


def primitive_from_minimal(
    kind: str, theta: FloatArray, r0: FloatArray, frame: LocalFrame
) -> Primitive:
    """The world primitive of a minimal vector ``theta`` with reference rotation ``r0``.

    Curvatures below :data:`FLAT_CURVATURE` (local units) and half-angles below
    :data:`MIN_HALF_ANGLE` are clamped so that a value type can still be built.
    """
    spec = kind_spec(kind)
    rot = rotation(spec, theta, r0)
    s, o = frame.scale, frame.origin
    if kind == "plane":
        return Plane(o + s * theta[0] * rot[:, 0], rot[:, 0])
    if kind == "torus":
        return Torus(o + s * theta[:3], rot[:, 1], s * theta[5], s * theta[6])
    _, k, centre, radius = _nearest(theta, rot)
    if kind == "sphere":
        return Sphere(o + s * centre, s * radius)
    a = rot[:, 1]
    if kind == "cylinder":
        return Cylinder(o + s * centre, a, s * radius)
    psi = float(theta[5])
    opening = np.sign(k) * (np.sign(psi) or 1.0) * a
    alpha = min(max(abs(psi), MIN_HALF_ANGLE), 0.5 * np.pi - 1e-9)
    apex = centre - (radius / np.tan(alpha)) * opening
    return Cone(o + s * apex, opening, alpha)


def natural_from_minimal(
    kind: str, theta: FloatArray, r0: FloatArray, frame: LocalFrame
) -> FloatArray:
    """``primitive_from_minimal(...).to_params()``, shape (n_params,)."""
    return primitive_from_minimal(kind, theta, r0, frame).to_params()


def _perp_foot(point: FloatArray, axis: FloatArray) -> FloatArray:
    """Foot of the perpendicular from the local origin onto the line ``point + t·axis``."""
    return point - (point @ axis) * axis


def minimal_from_primitive(
    primitive: Primitive, frame: LocalFrame, kind: str | None = None
) -> tuple[FloatArray, FloatArray]:
    """Minimal vector (with ``ω = 0``) and reference rotation of a world primitive.

    ``kind`` may differ from the primitive's own kind where one embeds in the other: a
    cylinder is a cone with ``ψ = 0``.

    Returns
    -------
    theta : (dof,) ndarray
    r0 : (3, 3) ndarray
    """
    kind = primitive.kind if kind is None else kind
    spec = kind_spec(kind)
    s, o = frame.scale, frame.origin
    src = primitive.kind
    if not (src == kind or (src == "cylinder" and kind == "cone")):
        raise InvalidInputError(
            f"initial primitive of kind {src!r} cannot start a {kind!r} fit"
        )
    theta = np.zeros(spec.dof)
    if isinstance(primitive, Plane):
        n = primitive.normal
        theta[0] = ((primitive.point - o) / s) @ n
        return theta, frame_from_axes(n)
    if isinstance(primitive, Torus):
        theta[:3] = (primitive.center - o) / s
        theta[5], theta[6] = primitive.major_radius / s, primitive.minor_radius / s
        return theta, frame_from_axes(_any_perp(primitive.axis), primitive.axis)
    if isinstance(primitive, Sphere):
        c = (primitive.center - o) / s
        r = primitive.radius / s
        nc = np.linalg.norm(c)
        n = c / nc if nc > 1e-12 else np.array([0.0, 0.0, 1.0])
        theta[0], theta[3] = nc - r, 1.0 / r
        return theta, frame_from_axes(n)
    if isinstance(primitive, Cylinder):
        a = primitive.axis
        c = _perp_foot((primitive.point - o) / s, a)
        r = primitive.radius / s
        psi = 0.0
    else:
        assert isinstance(primitive, Cone)
        a = primitive.axis
        apex = (primitive.apex - o) / s
        c = _perp_foot(apex, a)
        height = float((c - apex) @ a)
        if height <= 0:  # origin behind the apex: use the foot at the apex height + 1
            c, height = apex + a, 1.0
        r = height * np.tan(primitive.half_angle)
        psi = primitive.half_angle
    nc = np.linalg.norm(c)
    n = c / nc if nc > 1e-12 else _any_perp(a)
    rho = (nc - r) if nc > 1e-12 else -r
    theta[0], theta[4] = rho, 1.0 / r
    if kind == "cone":
        theta[5] = psi
    return theta, frame_from_axes(n, a)


def _any_perp(a: FloatArray) -> FloatArray:
    return frame_from_axes(a)[:, 1]


def finite_difference_jacobian(
    fun: Callable[[FloatArray], FloatArray], x: FloatArray, step: float = 1e-7
) -> FloatArray:
    """Central-difference Jacobian of ``fun`` at ``x``, shape (len(fun(x)), len(x))."""
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = step
        cols.append((fun(x + e) - fun(x - e)) / (2.0 * step))
    return np.column_stack(cols)
