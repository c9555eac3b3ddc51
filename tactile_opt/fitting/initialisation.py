"""Automatic starting points for the geometric fits (numpy only).

Every function works on *local* points (see :class:`~.parameterisations.LocalFrame`) and
returns a list of ``(theta, r0)`` starts; the fitter solves from each and keeps the lowest
cost. The strategies:

* **plane** — the weighted PCA normal (the exact orthogonal least-squares plane).
* **sphere** — the algebraic (Kåsa) sphere, and the PCA plane as a ``κ = 0`` start: the
  nearest-point parameterisation lets the solver grow curvature from a flat start.
* **cylinder** — a *direction search*: on a partial arc the largest principal direction is
  the axis in only a few per cent of cases (the chord spreads the points as much as the axis
  does), so the axis is tried at four directions in the plane of the two largest principal
  directions, each with an algebraic circle fit of the points projected along it.
* **cone** — the best cylinder (``ψ = 0``) and that cylinder opened by ``±ψ0`` either way.
* **torus** — from the best cylinder (tube radius and local tube direction): the centre of the
  torus is placed at several distances along several directions perpendicular to the tube;
  the starts are ranked by their initial cost and the best few are refined.
"""

from __future__ import annotations

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.fitting.parameterisations import frame_from_axes

__all__ = [
    "circle_algebraic",
    "cone_starts",
    "cylinder_starts",
    "pca",
    "plane_starts",
    "sphere_algebraic",
    "sphere_starts",
    "torus_starts",
]

Start = tuple[FloatArray, FloatArray]

#: Axis directions tried by the cylinder search, as angles in the (e1, e2) principal plane.
AXIS_SEARCH_ANGLES = (0.0, 0.25 * np.pi, 0.5 * np.pi, 0.75 * np.pi)
#: Initial cone half-angles tried either side of the cylinder [rad].
CONE_PSI0 = 0.25
#: Torus starts: major radius as multiples of the tube radius, and bend directions.
TORUS_RATIOS = (1.5, 2.5, 4.0)
TORUS_DIRECTIONS = 6


def pca(points: FloatArray, weights: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Weighted centroid (3,), principal standard deviations (3,) descending, and the
    principal directions as columns (3, 3)."""
    w = weights / np.sum(weights)
    m = w @ points
    c = points - m
    cov = (c * w[:, None]).T @ c
    vals, vecs = np.linalg.eigh(cov)
    order = np.argsort(vals)[::-1]
    return m, np.sqrt(np.clip(vals[order], 0.0, None)), vecs[:, order]


def sphere_algebraic(points: FloatArray, weights: FloatArray) -> tuple[FloatArray, float] | None:
    """Kåsa sphere: minimise ``Σ w (|p|² − 2c·p − k)²``; returns ``(centre, radius)`` or None
    if the linear system is singular."""
    a = np.column_stack([2.0 * points, np.ones(len(points))])
    b = np.sum(points**2, axis=1)
    sw = np.sqrt(weights)
    sol, *_ = np.linalg.lstsq(a * sw[:, None], b * sw, rcond=None)
    c, k = sol[:3], sol[3]
    r2 = k + c @ c
    if not np.isfinite(r2) or r2 <= 0:
        return None
    return c, float(np.sqrt(r2))


def circle_algebraic(uv: FloatArray, weights: FloatArray) -> tuple[FloatArray, float] | None:
    """Kåsa circle of 2-D points (N, 2); ``(centre (2,), radius)`` or None."""
    a = np.column_stack([2.0 * uv, np.ones(len(uv))])
    b = np.sum(uv**2, axis=1)
    sw = np.sqrt(weights)
    sol, _, rank, _ = np.linalg.lstsq(a * sw[:, None], b * sw, rcond=None)
    if rank < 3:
        return None
    c, k = sol[:2], sol[2]
    r2 = k + c @ c
    if not np.isfinite(r2) or r2 <= 0:
        return None
    return c, float(np.sqrt(r2))


def plane_starts(points: FloatArray, weights: FloatArray) -> list[Start]:
    """The PCA plane: ``n = e3``, ``ρ = m·n``."""
    m, _, e = pca(points, weights)
    n = e[:, 2]
    return [(np.array([m @ n, 0.0, 0.0]), frame_from_axes(n))]


def _nearest_point_theta(centre: FloatArray, radius: float, axis: FloatArray | None) -> Start:
    """``(ρ, 0…, κ)`` and ``R0`` of a sphere / cylinder whose centre (or axis foot) is
    ``centre`` (local units, perpendicular to ``axis`` for a cylinder)."""
    nc = np.linalg.norm(centre)
    if nc > 1e-12:
        n = centre / nc
    else:
        n = frame_from_axes(axis)[:, 1] if axis is not None else np.array([0.0, 0.0, 1.0])
    r0 = frame_from_axes(n, axis)
    return np.array([nc - radius, 1.0 / radius]), r0


def sphere_starts(points: FloatArray, weights: FloatArray) -> list[Start]:
    """The algebraic sphere and a flat (``κ = 0``) start on the PCA plane."""
    m, _, e = pca(points, weights)
    n = e[:, 2]
    starts: list[Start] = [(np.array([m @ n, 0.0, 0.0, 0.0]), frame_from_axes(n))]
    alg = sphere_algebraic(points, weights)
    if alg is not None:
        (rho, kappa), r0 = _nearest_point_theta(alg[0], alg[1], None)
        starts.insert(0, (np.array([rho, 0.0, 0.0, kappa]), r0))
    return starts


def cylinder_starts(points: FloatArray, weights: FloatArray) -> list[Start]:
    """One start per searched axis direction (algebraic circle, or flat if that fails)."""
    m, _, e = pca(points, weights)
    starts: list[Start] = []
    for ang in AXIS_SEARCH_ANGLES:
        axis = np.cos(ang) * e[:, 0] + np.sin(ang) * e[:, 1]
        basis = frame_from_axes(axis)  # columns: axis, u, v
        u, v = basis[:, 1], basis[:, 2]
        circ = circle_algebraic(np.column_stack([points @ u, points @ v]), weights)
        if circ is None:
            n = e[:, 2]
            starts.append((np.array([m @ n, 0.0, 0.0, 0.0, 0.0]), frame_from_axes(n, axis)))
            continue
        centre = circ[0][0] * u + circ[0][1] * v
        (rho, kappa), r0 = _nearest_point_theta(centre, circ[1], axis)
        starts.append((np.array([rho, 0.0, 0.0, 0.0, kappa]), r0))
    return starts


def cone_starts(cylinder_theta: FloatArray, cylinder_r0: FloatArray) -> list[Start]:
    """The fitted cylinder as a cone with ``ψ = 0`` and ``ψ = ±CONE_PSI0``."""
    return [
        (np.concatenate([cylinder_theta, [psi]]), cylinder_r0)
        for psi in (0.0, CONE_PSI0, -CONE_PSI0)
    ]


def torus_starts(
    axis_point: FloatArray, tube_axis: FloatArray, tube_radius: float
) -> list[Start]:
    """Torus starts around a fitted cylinder ``(axis_point, tube_axis, tube_radius)``."""
    basis = frame_from_axes(tube_axis)
    u, v = basis[:, 1], basis[:, 2]
    starts: list[Start] = []
    for k in range(TORUS_DIRECTIONS):
        phi = 2.0 * np.pi * k / TORUS_DIRECTIONS
        m = np.cos(phi) * u + np.sin(phi) * v
        torus_axis = np.cross(tube_axis, m)
        for ratio in TORUS_RATIOS:
            big = ratio * tube_radius
            centre = axis_point + big * m
            theta = np.array([*centre, 0.0, 0.0, big, tube_radius])
            starts.append((theta, frame_from_axes(m, torus_axis)))
    return starts
