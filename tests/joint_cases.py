"""Generating pairs for the joint fits of a reducer's edge and an elbow's end: a cylinder
coaxial with a cone meeting it at a sharp edge, and a cylinder tangent to a torus. Dimensions
and poses are random (``rng``); the points carry Gaussian noise ``sigma`` [m] along the
surface normal."""

from __future__ import annotations

import numpy as np

from tactile_opt.geometry import Cone, Cylinder, Torus
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.kinds.patches import random_pose


def _noisy(rng: np.random.Generator, prim, pts: np.ndarray, sigma: float) -> np.ndarray:
    return pts + sigma * rng.standard_normal(len(pts))[:, None] * prim.normal_at(pts)


def reducer_pair(
    rng: np.random.Generator, n_cyl: int, n_cone: int, sigma: float, *, arc: float = 2 * np.pi
) -> tuple[Cylinder, Cone, np.ndarray, np.ndarray]:
    """A pipe of radius ``R ~ U(0.06, 0.15)`` m ending at a sharp edge in a converging cone of
    half-angle ``U(8°, 30°)`` down to ``R·U(0.5, 0.8)``; touches over ``arc`` [rad] of azimuth,
    up to ``R`` before the edge and all along the taper."""
    cyl, cone, _, pc, pk = _reducer(rng, n_cyl, n_cone, sigma, arc)
    return cyl, cone, pc, pk


def _reducer(
    rng: np.random.Generator, n_cyl: int, n_cone: int, sigma: float, arc: float
) -> tuple[Cylinder, Cone, float, np.ndarray, np.ndarray]:
    """:func:`reducer_pair`, with the taper's small radius [m]."""
    big = rng.uniform(0.06, 0.15)
    alpha = np.radians(rng.uniform(8.0, 30.0))
    small = big * rng.uniform(0.5, 0.8)
    cyl = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], big)  # the edge circle at z = 0
    apex = np.array([0.0, 0.0, big / np.tan(alpha)])
    cone = Cone(apex, [0.0, 0.0, -1.0], alpha)
    rot, shift = random_pose(rng)
    cyl, cone = cyl.transformed(rot, shift), cone.transformed(rot, shift)
    a0 = rng.uniform(0, 2 * np.pi)
    pc = cyl.sample(rng, n_cyl, angle_range=(a0, a0 + arc), height_range=(-big, 0.0))
    pk = cone.sample(rng, n_cone, slant_range=(small / np.sin(alpha), big / np.sin(alpha)),
                     angle_range=(a0, a0 + arc))
    return cyl, cone, small, _noisy(rng, cyl, pc, sigma), _noisy(rng, cone, pk, sigma)


def elbow_pair(
    rng: np.random.Generator, n_cyl: int, n_torus: int, sigma: float, *,
    tube_arc: float = 2 * np.pi,
) -> tuple[Cylinder, Torus, np.ndarray, np.ndarray]:
    """A bend of tube radius ``r ~ U(0.05, 0.12)`` m, bend radius ``r·U(1.5, 4)`` over
    ``U(45°, 90°)``, and the straight pipe it continues tangentially at its first end; touches
    over ``tube_arc`` [rad] of the tube, up to ``2r`` along the pipe."""
    small = rng.uniform(0.05, 0.12)
    big = small * rng.uniform(1.5, 4.0)
    bend = np.radians(rng.uniform(45.0, 90.0))
    rot, shift = random_pose(rng)
    torus = Torus([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], big, small).transformed(rot, shift)
    e1, e2 = orthonormal_frame(torus.axis)
    cyl = Cylinder(torus.center + big * e1, e2, small)  # tangent to the centre circle at u = 0
    v0 = rng.uniform(0, 2 * np.pi)
    pt = torus.sample(rng, n_torus, major_range=(0.0, bend), minor_range=(v0, v0 + tube_arc))
    pc = cyl.sample(rng, n_cyl, angle_range=(v0, v0 + tube_arc), height_range=(-2 * small, 0.0))
    return cyl, torus, _noisy(rng, cyl, pc, sigma), _noisy(rng, torus, pt, sigma)


def elbow_triple(
    rng: np.random.Generator, n_leg: int, n_torus: int, sigma: float
) -> tuple[tuple[Cylinder, Torus, Cylinder], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """:func:`elbow_pair` with the second leg too (tangent at the bend's other end); touches
    all round the tube."""
    cyl, torus, pc, pt = elbow_pair(rng, n_leg, n_torus, sigma)
    e1, e2 = orthonormal_frame(torus.axis)
    u = np.arctan2((pt - torus.center) @ e2, (pt - torus.center) @ e1)
    bend = float(np.max(np.mod(u, 2 * np.pi)))
    radial = np.cos(bend) * e1 + np.sin(bend) * e2
    tangent = -np.sin(bend) * e1 + np.cos(bend) * e2  # along increasing u: beyond the bend
    leg = Cylinder(torus.center + torus.major_radius * radial, tangent, torus.minor_radius)
    p2 = leg.sample(rng, n_leg, height_range=(0.0, 2 * torus.minor_radius))
    return (cyl, torus, leg), (pc, pt, _noisy(rng, leg, p2, sigma))


def reducer_triple(
    rng: np.random.Generator, n_pipe: int, n_cone: int, sigma: float
) -> tuple[tuple[Cylinder, Cone, Cylinder], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """:func:`reducer_pair` with the small pipe too, on the same axis beyond the taper's small
    edge; touches all round, up to ``2R`` along each pipe."""
    cyl, cone, small, pc, pk = _reducer(rng, n_pipe, n_cone, sigma, 2 * np.pi)
    big = cyl.radius
    edge = cone.apex + (small / np.tan(cone.half_angle)) * cone.axis
    pipe = Cylinder(edge, -cone.axis, small)  # the small pipe leaves the edge towards the apex
    ps = pipe.sample(rng, n_pipe, height_range=(0.0, 2 * big))
    return (cyl, cone, pipe), (pc, pk, _noisy(rng, pipe, ps, sigma))


def eccentric_triple(
    rng: np.random.Generator, n_pipe: int, n_cone: int, sigma: float
) -> tuple[tuple[Cylinder, Cone, Cylinder], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """An eccentric reducer as the fittings library draws it (flat side a line ``ℓ`` shared by
    both pipes, the taper the right circular cone through both rims with ``ℓ`` a generatrix):
    big radius ``R ~ U(0.1, 0.2)`` m, small ``R·U(0.55, 0.85)``, length ``2R·U(0.6, 0.9)``,
    in a random pose; touches all round, up to ``2R`` along each pipe beyond its seam, and on
    the taper between the seams (the planes of
    :func:`~tactile_opt.segmentation.joints.seam_plane`, where the wall is the cone's)."""
    from tactile_opt.segmentation.joints import reducer_pieces

    big = rng.uniform(0.1, 0.2)
    small = big * rng.uniform(0.55, 0.85)
    length = 2.0 * big * rng.uniform(0.6, 0.9)
    e = big - small
    z = np.array([0.0, 0.0, 1.0])
    o1, o2 = np.zeros(3), np.array([-e, 0.0, -length])
    apex = o1 + (o2 - o1) * big / e
    axis = (o1 - apex) / np.linalg.norm(o1 - apex)
    rot, shift = random_pose(rng)
    c1 = Cylinder(o1, z, big).transformed(rot, shift)
    cone = Cone(apex, axis, float(np.arctan(e / length))).transformed(rot, shift)
    c2 = Cylinder(o2, z, small).transformed(rot, shift)
    groups = []
    for j, (prim, n) in enumerate(((c1, n_pipe), (cone, n_cone), (c2, n_pipe))):
        pts = np.empty((0, 3))
        while len(pts) < n:
            if j == 1:
                cand = cone.sample(rng, 4 * n, slant_range=(0.0, 2 * big / np.sin(cone.half_angle)))
            else:
                cand = prim.sample(rng, 4 * n, height_range=(-2 * big - length, 2 * big))
            pts = np.concatenate([pts, cand[reducer_pieces((c1, c2), cone, cand) == j]])
        groups.append(_noisy(rng, prim, pts[:n], sigma))
    return (c1, cone, c2), (groups[0], groups[1], groups[2])
