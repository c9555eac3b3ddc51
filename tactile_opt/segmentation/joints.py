"""The joints of pipe fittings: when a cylinder and a cone, or a cylinder and a torus, meet as
a reducer's sharp edge or an elbow's tangent end, and where (the seams that split a whole
fitting's touches into its pieces: :func:`elbow_pieces`, :func:`reducer_pieces`).

Both tests compare the *unconstrained* fits with the joint's geometry within their
uncertainty (``n_std`` standard deviations from the fits' covariances, plus ``n_std`` σ of
touch noise for positions), as :mod:`~tactile_opt.segmentation.relations` does for a sphere
tangent to a cylinder; the joint fit itself is
:func:`~tactile_opt.fitting.fit_cylinder_coaxial_cone` /
:func:`~tactile_opt.fitting.fit_cylinder_tangent_torus`.

* **Coaxial cone** (a reducer): the cone's axis is parallel to the cylinder's and its apex
  on the cylinder's axis line; the half-angle is significantly above zero (else it is a
  cylinder and the joint a step, ``coaxial-cylinders``). The edge is the circle where the
  cone's radius is the cylinder's (:func:`coaxial_edge`).
* **Eccentric pipes** (an eccentric reducer, flat on one side): two parallel pipes whose axes
  are ``|R₁ − R₂|`` apart, so they touch along a line ``ℓ``; the taper is the cone that holds
  ``ℓ`` as a generatrix (:func:`eccentric_pipes`, :func:`eccentric_taper`). Its seams with the
  pipes are planes (a cone and a cylinder tangent along a line meet in that line and a plane
  conic, :func:`seam_plane`).
* **Tangent torus** (an elbow's end): the tube radius is the cylinder's, the cylinder's axis
  is perpendicular to the torus axis, lies in its equatorial plane, and passes at the bend
  radius ``R`` from its centre, so it touches the centre circle at the joint
  (:func:`tangent_point`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray, frozen
from tactile_opt.fitting import FitResult
from tactile_opt.geometry import Cone, Cylinder, Torus
from tactile_opt.geometry.frames import axis_angle

__all__ = [
    "EdgeCircle",
    "bend_from_legs",
    "coaxial_cone",
    "coaxial_edge",
    "coaxial_pipes",
    "eccentric_pipes",
    "eccentric_taper",
    "eccentric_taper_through",
    "elbow_pieces",
    "reducer_pieces",
    "seam_plane",
    "tangent_point",
    "tangent_torus",
]


@dataclass(frozen=True)
class EdgeCircle:
    """A circle in space: where a reducer's cylinder meets its cone.

    Attributes
    ----------
    center : (3,) ndarray
        Centre [m], on the shared axis.
    normal : (3,) ndarray
        Unit normal of its plane (the cylinder's axis).
    radius : float
        Radius [m] (the cylinder's).
    """

    center: FloatArray
    normal: FloatArray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", frozen(np.array(self.center, dtype=float)))
        object.__setattr__(self, "normal", frozen(np.array(self.normal, dtype=float)))


def _trace(cov: FloatArray, sl: slice) -> float:
    v = float(np.trace(np.asarray(cov)[sl, sl]))
    return v if np.isfinite(v) else np.inf


def _spreads(a: FitResult, b: FitResult) -> tuple[float, float]:
    """Combined position [m] and direction [rad] standard deviations of two fits (both kinds
    store a point in params 0:3 and an axis in 3:6)."""
    pos = np.sqrt(_trace(a.covariance, slice(0, 3)) + _trace(b.covariance, slice(0, 3)))
    ang = np.sqrt(_trace(a.covariance, slice(3, 6)) + _trace(b.covariance, slice(3, 6)))
    return float(pos), float(ang)


def _spread_at(c: FitResult, other: FitResult, at: FloatArray) -> float:
    """Combined position standard deviation [m] of the cylinder fit ``c``'s axis line and of
    ``other``'s reference point, compared at ``at``: the line's own position spread plus its
    direction's spread carried over the lever from the cylinder's reference point to ``at``
    (a shallow cone's apex lies far beyond the touches, where an axis tilt within the
    uncertainty moves the line by more than its position spread)."""
    pos, _ = _spreads(c, other)
    cyl: Cylinder = c.primitive  # type: ignore[assignment]
    lever = float((np.asarray(at) - cyl.point) @ cyl.axis)
    return float(np.hypot(pos, np.sqrt(_trace(c.covariance, slice(3, 6))) * lever))


def _off_line(point: FloatArray, line_point: FloatArray, axis: FloatArray) -> float:
    """Distance [m] of ``point`` from the line ``line_point + t·axis``."""
    q = np.asarray(point) - np.asarray(line_point)
    return float(np.linalg.norm(q - (q @ axis) * axis))


def coaxial_cone(c: FitResult, k: FitResult, sigma: float, n_std: float = 3.0) -> bool:
    """Do a cylinder fit ``c`` and a cone fit ``k`` look like a reducer's two sides (module
    docstring), with touch noise ``sigma`` [m]?"""
    cyl: Cylinder = c.primitive  # type: ignore[assignment]
    cone: Cone = k.primitive  # type: ignore[assignment]
    _, ang = _spreads(c, k)
    if axis_angle(cyl.axis, cone.axis) > n_std * ang + 1e-9:
        return False
    if cone.half_angle <= n_std * k.std["half_angle"]:
        return False  # not distinguishable from a cylinder: no edge
    pos = _spread_at(c, k, cone.apex)
    return _off_line(cone.apex, cyl.point, cyl.axis) <= n_std * (pos + sigma)


def coaxial_pipes(a: FitResult, b: FitResult, sigma: float, n_std: float = 3.0) -> bool:
    """Do two cylinder fits look like a reducer's two pipes: one axis line (each pipe's point
    on the other's axis, within the lever-carried spread of :func:`_spread_at` plus ``n_std``
    σ), and radii that differ by more than ``n_std`` of their combined standard deviation
    (else they are one bore)?"""
    ca: Cylinder = a.primitive  # type: ignore[assignment]
    cb: Cylinder = b.primitive  # type: ignore[assignment]
    _, ang = _spreads(a, b)
    if axis_angle(ca.axis, cb.axis) > n_std * ang + 1e-9:
        return False
    if abs(ca.radius - cb.radius) <= n_std * np.hypot(a.std["radius"], b.std["radius"]):
        return False
    for c, other in ((a, b), (b, a)):
        cyl: Cylinder = c.primitive  # type: ignore[assignment]
        at = other.primitive.point  # type: ignore[attr-defined]
        if _off_line(at, cyl.point, cyl.axis) > n_std * (_spread_at(c, other, at) + sigma):
            return False
    return True


def eccentric_pipes(a: FitResult, b: FitResult, sigma: float, n_std: float = 3.0) -> bool:
    """Do two cylinder fits look like an eccentric reducer's two pipes: parallel axes (within
    ``n_std`` combined standard deviations), radii that differ significantly (as
    :func:`coaxial_pipes`), and axis lines ``|R₁ − R₂|`` apart, so that the pipes touch along a
    line (within the lever-carried position spread of :func:`_spread_at`, the radii's, and
    ``n_std`` σ)?"""
    ca: Cylinder = a.primitive  # type: ignore[assignment]
    cb: Cylinder = b.primitive  # type: ignore[assignment]
    _, ang = _spreads(a, b)
    if axis_angle(ca.axis, cb.axis) > n_std * ang + 1e-9:
        return False
    gap = abs(ca.radius - cb.radius)
    gap_std = float(np.hypot(a.std["radius"], b.std["radius"]))
    if gap <= n_std * gap_std:
        return False
    for c, other in ((a, b), (b, a)):
        cyl: Cylinder = c.primitive  # type: ignore[assignment]
        at = other.primitive.point  # type: ignore[attr-defined]
        tol = n_std * (_spread_at(c, other, at) + sigma + gap_std)
        if abs(_off_line(at, cyl.point, cyl.axis) - gap) > tol:
            return False
    return True


def _flat_side(pipes: tuple[Cylinder, Cylinder]) -> tuple[FloatArray, FloatArray]:
    """A point on the line where two parallel, internally tangent pipes touch (their external
    homothety centre ``(R₁ C₂ − R₂ C₁) / (R₁ − R₂)``) and the unit direction from the pipes'
    axes towards it, perpendicular to them; shapes (3,), (3,)."""
    c1, c2 = pipes
    point = (c1.radius * c2.point - c2.radius * c1.point) / (c1.radius - c2.radius)
    q = point - c1.point
    u = q - (q @ c1.axis) * c1.axis
    return point, u / max(float(np.linalg.norm(u)), 1e-300)


def eccentric_taper(pipes: tuple[Cylinder, Cylinder], cone: Cone) -> Cone:
    """The cone of half-angle ``cone.half_angle`` that holds the pipes' line of contact
    (:func:`_flat_side`) as a generatrix, its axis tilted from the pipes' towards their axes
    and opening the way ``cone`` does, its apex the foot of ``cone``'s on that line: a start of
    :func:`~tactile_opt.fitting.fit_eccentric_reducer` from a free taper fit."""
    point, u = _flat_side(pipes)
    d = pipes[0].axis if float(pipes[0].axis @ cone.axis) >= 0.0 else -pipes[0].axis
    alpha = cone.half_angle
    apex = point + float((cone.apex - point) @ d) * d
    return Cone(apex, np.cos(alpha) * d - np.sin(alpha) * u, alpha)


def eccentric_taper_through(
    pipes: tuple[Cylinder, Cylinder],
    pipe_points: tuple[FloatArray, FloatArray],
    taper_points: FloatArray,
    n_angles: int = 30,
    n_heights: int = 40,
) -> Cone | None:
    """The cone holding the pipes' line of contact as a generatrix (as :func:`eccentric_taper`)
    that fits ``taper_points`` best, from the pipes and the touches alone: half-angles spaced
    geometrically over 1°–30° times positions of the big pipe's seam along the axis over the
    taper touches' span (± the big radius), by the summed squared distances. A start when the
    taper's own cone fit is no use (a patch a tilted cylinder explains gives a cone of
    half-angle near 0 with its apex metres away). None if the pipes' touches do not tell which
    way the taper opens."""
    big, small = (0, 1) if pipes[0].radius >= pipes[1].radius else (1, 0)
    point, u = _flat_side(pipes)
    d = pipes[0].axis
    rise = float(np.mean(np.asarray(pipe_points[big]) @ d)
                 - np.mean(np.asarray(pipe_points[small]) @ d))
    if rise == 0.0:
        return None
    d = d if rise > 0.0 else -d  # towards the big pipe: the way the taper opens
    pts = np.asarray(taper_points)
    h = (pts - point) @ d
    radius = pipes[big].radius
    best: tuple[float, Cone] | None = None
    for alpha in np.geomspace(np.radians(1.0), np.radians(30.0), n_angles):
        axis = np.cos(alpha) * d - np.sin(alpha) * u
        for seam in np.linspace(h.min() - radius, h.max() + radius, n_heights):
            cone = Cone(point + (seam - radius / np.tan(alpha)) * d, axis, alpha)
            cost = float(np.sum(cone.signed_distance(pts) ** 2))
            if best is None or cost < best[0]:
                best = (cost, cone)
    return None if best is None else best[1]


def tangent_torus(c: FitResult, t: FitResult, sigma: float, n_std: float = 3.0) -> bool:
    """Do a cylinder fit ``c`` and a torus fit ``t`` look like an elbow's straight end and its
    bend (module docstring), with touch noise ``sigma`` [m]?"""
    cyl: Cylinder = c.primitive  # type: ignore[assignment]
    tor: Torus = t.primitive  # type: ignore[assignment]
    dr = abs(tor.minor_radius - cyl.radius)
    if dr > n_std * (np.hypot(t.std["minor_radius"], c.std["radius"]) + sigma):
        return False
    _, ang = _spreads(c, t)
    if abs(0.5 * np.pi - axis_angle(cyl.axis, tor.axis)) > n_std * ang + 1e-9:
        return False
    tol = n_std * (_spread_at(c, t, tor.center) + sigma)
    if abs(float((cyl.point - tor.center) @ tor.axis)) > tol:
        return False  # the pipe's axis is off the bend's plane
    lever = _off_line(tor.center, cyl.point, cyl.axis)
    return abs(lever - tor.major_radius) <= tol + n_std * t.std["major_radius"]


def bend_from_legs(
    legs: tuple[Cylinder, Cylinder],
    leg_points: tuple[FloatArray, FloatArray],
    bend_points: FloatArray,
    n_radii: int = 80,
    widest: float = 10.0,
) -> Torus | None:
    """The bend tangent to both legs whose axis lines meet, of the radius that fits
    ``bend_points`` best: a start of :func:`~tactile_opt.fitting.fit_elbow` from the legs alone.

    The legs leave the point ``X`` where their axes pass closest, along ``e₁``, ``e₂`` (towards
    the bulk of their own touches) at an angle ``β``; a bend of radius ``R`` touches both axis
    lines at ``R / tan(β/2)`` from ``X``, its centre at ``R / sin(β/2)`` from ``X`` on the
    bisector and its axis ``e₁ × e₂``, its tube the legs' mean radius ``r``. ``R`` is chosen on
    ``n_radii`` values spaced geometrically from ``1.05 r`` to ``widest · r`` (a bend radius
    of 1-1.5 pipe diameters in ASME B16.9 elbows) by the summed squared distances of
    ``bend_points``. None if the legs are nearly parallel or antiparallel."""
    c1, c2 = legs
    w = c2.point - c1.point
    k = float(c1.axis @ c2.axis)
    if 1.0 - abs(k) < 1e-6:
        return None
    s1 = float((w @ c1.axis - k * (w @ c2.axis)) / (1.0 - k * k))
    s2 = float((k * (w @ c1.axis) - w @ c2.axis) / (1.0 - k * k))
    x = 0.5 * (c1.point + s1 * c1.axis + c2.point + s2 * c2.axis)
    dirs = []
    for cyl, pts in zip(legs, leg_points, strict=True):
        h = (np.asarray(pts) - x) @ cyl.axis
        dirs.append(cyl.axis if float(np.median(h)) >= 0.0 else -cyl.axis)
    beta = float(np.arccos(np.clip(dirs[0] @ dirs[1], -1.0, 1.0)))
    if not 0.05 < beta < np.pi - 0.05:
        return None
    r = 0.5 * (c1.radius + c2.radius)
    bisector = (dirs[0] + dirs[1]) / np.linalg.norm(dirs[0] + dirs[1])
    axis = np.cross(dirs[0], dirs[1])
    axis /= np.linalg.norm(axis)
    best: tuple[float, Torus] | None = None
    for radius in np.geomspace(1.05 * r, widest * r, n_radii):
        tor = Torus(x + (radius / np.sin(0.5 * beta)) * bisector, axis, radius, r)
        cost = float(np.sum(tor.signed_distance(np.asarray(bend_points)) ** 2))
        if best is None or cost < best[0]:
            best = (cost, tor)
    return None if best is None else best[1]


def coaxial_edge(cylinder: Cylinder, cone: Cone) -> EdgeCircle:
    """The circle where the cone's radius equals the cylinder's: centre on the cone's axis at
    ``R / tan α`` from the apex, in the plane normal to the cylinder's axis (a joint fit makes
    the two axes one)."""
    center = cone.apex + (cylinder.radius / np.tan(cone.half_angle)) * cone.axis
    return EdgeCircle(center, cylinder.axis, float(cylinder.radius))


def tangent_point(cylinder: Cylinder, torus: Torus) -> FloatArray:
    """Where the cylinder's axis touches the torus's centre circle: the foot of the torus
    centre on the axis line, shape (3,) [m]."""
    q = torus.center - cylinder.point
    return cylinder.point + float(q @ cylinder.axis) * cylinder.axis


def seam_plane(cylinder: Cylinder, other: Cone | Torus) -> tuple[FloatArray, FloatArray]:
    """The plane where a fitting's cylinder ends and its cone or torus begins: a point on it
    and its unit normal (either sense), shapes (3,), (3,).

    A reducer's edge circle lies in it (:func:`coaxial_edge`; the normal is the cylinder's
    axis); an elbow's seam plane passes through the bend's centre and the leg's tangent point
    (:func:`tangent_point`) and holds the bend's axis (:func:`elbow_pieces`). A cone whose
    axis is tilted from the cylinder's (by more than half its half-angle) is an eccentric
    reducer's taper, tangent to the pipe along a generatrix ``ℓ``
    (:func:`~tactile_opt.fitting.fit_eccentric_reducer`): the rest of their intersection is
    the conic in the plane through the point of ``ℓ`` at ``R / tan α`` from the apex and the
    point of the far generatrix at distance ``2R`` from ``ℓ``, normal to the plane of the axes
    (its normal ``2 d − tan α · u``: ``d`` the pipe's axis along the opening, ``u`` from the
    pipe's axis towards ``ℓ``).
    """
    if not isinstance(other, Cone):
        return tangent_point(cylinder, other), np.asarray(cylinder.axis, dtype=float)
    if axis_angle(cylinder.axis, other.axis) <= 0.5 * other.half_angle:
        edge = coaxial_edge(cylinder, other)
        return edge.center, np.asarray(edge.normal, dtype=float)
    d = cylinder.axis if float(cylinder.axis @ other.axis) >= 0.0 else -cylinder.axis
    q = other.apex - cylinder.point
    u = q - (q @ d) * d
    u /= max(float(np.linalg.norm(u)), 1e-300)
    t = float(np.tan(other.half_angle))
    normal = 2.0 * d - t * u
    return other.apex + (cylinder.radius / t) * d, normal / np.linalg.norm(normal)


def elbow_pieces(
    legs: tuple[Cylinder, Cylinder], bend: Torus, points: FloatArray
) -> np.ndarray:
    """Which piece of an elbow each point lies on: 0 the first leg, 1 the bend, 2 the second
    leg; shape (N,) of int.

    The pieces meet at the seam planes through the bend's centre and each leg's tangent point
    (the foot of the perpendicular from the centre to the leg's axis). A point belongs to the
    bend when its azimuth about the bend's axis lies in the wedge between the two seams, else
    to the leg whose seam is nearer in azimuth. Near a seam a tangent leg and the bend are
    almost the same surface, so the nearer surface cannot tell them apart; the seams can.
    """
    pts = np.asarray(points, dtype=float)
    axis = bend.axis
    feet = []
    for leg in legs:
        d = tangent_point(leg, bend) - bend.center
        d -= (d @ axis) * axis
        feet.append(d / max(np.linalg.norm(d), 1e-300))
    e1 = feet[0]
    e2 = np.cross(axis, e1)
    end = float(np.mod(np.arctan2(feet[1] @ e2, feet[1] @ e1), 2 * np.pi))
    if end > np.pi:  # the bend turns the other way about the axis
        e2, end = -e2, 2 * np.pi - end
    rel = pts - bend.center
    u = np.mod(np.arctan2(rel @ e2, rel @ e1), 2 * np.pi)
    out = np.where(u <= end, 1, 0)
    beyond = u > end
    # outside the wedge: the nearer seam in azimuth (0 at u = 0 = 2π, the second at ``end``)
    out[beyond & (u - end < 2 * np.pi - u)] = 2
    return out.astype(np.int64)


def reducer_pieces(pipes: tuple[Cylinder, Cylinder], taper: Cone, points: FloatArray) -> np.ndarray:
    """Which piece of a reducer each point lies on: 0 the first pipe, 1 the taper, 2 the
    second pipe; shape (N,) of int.

    The pieces meet at the seam planes (:func:`seam_plane`; they are parallel: a concentric
    reducer's edge circles are normal to the taper's axis, which a joint fit makes the pipes'
    too, and an eccentric reducer's seams have one normal). A point belongs to the taper when
    its height along the normal lies between the two seams, else to the pipe whose seam it
    lies beyond. Near an edge of a shallow taper the pipe and the taper are almost the same
    surface, so the nearer surface cannot tell them apart; the seams can.
    """
    pts = np.asarray(points, dtype=float)
    seams = [seam_plane(p, taper) for p in pipes]
    normal = seams[0][1]
    h = (pts - taper.apex) @ normal
    edges = [float((point - taper.apex) @ normal) for point, _ in seams]
    low, high = (0, 2) if edges[0] <= edges[1] else (2, 0)
    out = np.ones(len(pts), dtype=np.int64)
    out[h < min(edges)] = low
    out[h > max(edges)] = high
    return out
