"""Sampled intersection curves between fitted primitives (numpy only), for the map and its
pictures.

Every curve is found the same way: walk once around the first cylinder,
``x(θ, s) = c + r (cos θ u + sin θ v) + s a``, and solve the other surface's equation for the
height ``s`` (linear for a plane, quadratic for a sphere or a cylinder). Where the two roots
exist on an interval of θ they join into one closed loop; where they exist all the way round
they are two closed curves. A curve is returned as an ``(M, 3)`` polyline [m]; a result is a
list of polylines (possibly empty).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from tactile_opt._validation import FloatArray, as_positive
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry import Cylinder, Plane, Primitive, Sphere, orthonormal_frame

__all__ = [
    "intersect_cylinder_plane",
    "intersect_cylinder_sphere",
    "intersect_cylinders",
    "intersection_curves",
]

#: |cos| of the angle between an axis and a plane / axis below which they count as parallel.
PARALLEL_TOL = 1e-9


def _circle(cyl: Cylinder, n: int) -> tuple[FloatArray, FloatArray]:
    """Angles (n,) and circle points (n, 3) of the cylinder's section through ``point``."""
    u, v = orthonormal_frame(cyl.axis)
    theta = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    ring = cyl.point + cyl.radius * (np.cos(theta)[:, None] * u + np.sin(theta)[:, None] * v)
    return theta, ring


def _runs(mask: FloatArray) -> list[FloatArray]:
    """Index arrays of the circular runs of True in ``mask`` (one full run if all True)."""
    n = mask.size
    if mask.all():
        return [np.arange(n)]
    if not mask.any():
        return []
    start = int(np.argmin(mask))  # a False entry: unroll the circle from there
    idx = (np.arange(n) + start) % n
    m = mask[idx]
    runs, cur = [], []
    for i, ok in zip(idx, m, strict=True):
        if ok:
            cur.append(i)
        elif cur:
            runs.append(np.array(cur))
            cur = []
    if cur:
        runs.append(np.array(cur))
    return runs


def _quadratic_curves(
    cyl: Cylinder, ring: FloatArray, qa: FloatArray, qb: FloatArray, qc: FloatArray
) -> list[FloatArray]:
    """Curves from the roots of ``qa s² + 2 qb s + qc = 0`` along the cylinder's axis."""
    disc = qb * qb - qa * qc
    ok = disc >= 0.0
    root = np.sqrt(np.where(ok, disc, 0.0))
    s_plus = (-qb + root) / qa
    s_minus = (-qb - root) / qa
    plus = ring + s_plus[:, None] * cyl.axis
    minus = ring + s_minus[:, None] * cyl.axis
    curves = []
    for run in _runs(ok):
        if run.size == ok.size:  # roots all the way round: two closed curves
            curves += [np.vstack([plus, plus[:1]]), np.vstack([minus, minus[:1]])]
        else:  # one loop through both branches
            curves.append(np.vstack([plus[run], minus[run][::-1], plus[run][:1]]))
    return curves


def intersect_cylinder_plane(
    cylinder: Cylinder, plane: Plane, n: int = 256, *, half_length: float = 1.0
) -> list[FloatArray]:
    """The ellipse (or, for a plane parallel to the axis, the two lines of length
    ``2·half_length`` [m] centred on ``cylinder.point``) where a plane cuts a cylinder."""
    half_length = as_positive(half_length, "half_length")
    _, ring = _circle(cylinder, n)
    na = float(plane.normal @ cylinder.axis)
    offset = (ring - plane.point) @ plane.normal
    if abs(na) > PARALLEL_TOL:
        pts = ring - (offset / na)[:, None] * cylinder.axis
        return [np.vstack([pts, pts[:1]])]
    # parallel: generator lines where the ring meets the plane
    u, v = orthonormal_frame(cylinder.axis)
    d = float((cylinder.point - plane.point) @ plane.normal)
    nu, nv = float(plane.normal @ u), float(plane.normal @ v)
    amp = cylinder.radius * np.hypot(nu, nv)
    if abs(d) > amp:
        return []
    phase = np.arctan2(nv, nu)
    s = np.linspace(-half_length, half_length, n)
    lines = []
    for sign in (1.0, -1.0):
        th = phase + sign * np.arccos(np.clip(-d / amp, -1.0, 1.0))
        base = cylinder.point + cylinder.radius * (np.cos(th) * u + np.sin(th) * v)
        lines.append(base + s[:, None] * cylinder.axis)
    return lines[:1] if abs(abs(d) - amp) < 1e-15 else lines


def intersect_cylinder_sphere(cylinder: Cylinder, sphere: Sphere, n: int = 256) -> list[FloatArray]:
    """The curve(s) where a sphere meets a cylinder (two circles for a centre on the axis)."""
    _, ring = _circle(cylinder, n)
    w = ring - sphere.center
    qb = w @ cylinder.axis
    qc = np.einsum("ij,ij->i", w, w) - sphere.radius**2
    return _quadratic_curves(cylinder, ring, np.ones(n), qb, qc)


def intersect_cylinders(first: Cylinder, second: Cylinder, n: int = 256) -> list[FloatArray]:
    """The curve(s) where two cylinders meet (a bore junction); parallel axes have no
    isolated curve and give ``[]``."""
    _, ring = _circle(first, n)
    a2 = second.axis
    pa = first.axis - (first.axis @ a2) * a2
    qa = float(pa @ pa)
    if qa < PARALLEL_TOL**2:
        return []
    w = ring - second.point
    pw = w - (w @ a2)[:, None] * a2
    qb = pw @ pa
    qc = np.einsum("ij,ij->i", pw, pw) - second.radius**2
    return _quadratic_curves(first, ring, np.full(n, qa), qb, qc)


_PAIRS: dict[tuple[str, str], Callable[..., list[FloatArray]]] = {
    ("cylinder", "plane"): intersect_cylinder_plane,
    ("cylinder", "sphere"): intersect_cylinder_sphere,
    ("cylinder", "cylinder"): intersect_cylinders,
}


def intersection_curves(first: Primitive, second: Primitive, n: int = 256) -> list[FloatArray]:
    """Sampled intersection curves of two primitives, in either order, as (M, 3) polylines.

    Raises
    ------
    InvalidInputError
        For a pair of kinds without an intersection routine (the message lists the pairs).
    """
    if n < 8:
        raise InvalidInputError(f"n must be >= 8 samples, got {n}")
    key = (first.kind, second.kind)
    if key in _PAIRS:
        return _PAIRS[key](first, second, n)
    if key[::-1] in _PAIRS:
        return _PAIRS[key[::-1]](second, first, n)
    valid = ", ".join(f"{a}-{b}" for a, b in _PAIRS)
    raise InvalidInputError(f"no intersection routine for {key[0]}-{key[1]}; valid: {valid}")
