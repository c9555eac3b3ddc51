"""Seeding a bend between two pipes: :func:`elbow_seeds`.

A bend whose touches never form a seed of their own is mapped as its two legs: the legs'
cylinders absorb the bend's touches near the seams (a tangent bend leaves the extended pipe
slowly), and the touches further in stay unexplained, too scattered for a torus seed. Two
cylinders of one radius whose axes meet are, between them, either a mitred joint or an elbow.
This pass asks the second question directly.

For every such pair (the ``intersecting-cylinders`` pre-screen of
:mod:`~tactile_opt.segmentation.relations` and equal radii within the fits' uncertainty) the
bends tangent to both legs form a one-parameter family: with ``d₁, d₂`` the legs' directions
away from the axes' meeting point ``X`` (towards their touches) at angle ``φ``, the bend of
radius ``R`` has its centre on the bisector at ``R / sin(φ/2)`` from ``X`` and meets each leg
``R / tan(φ/2)`` from ``X``. Over the legs' touches and the unexplained touches near the joint,
split into leg, bend, leg by the seams (:func:`~tactile_opt.segmentation.joints.elbow_pieces`),
``R`` is chosen on a grid to explain the most touches within the gate (ties: the least
truncated squared distance). The elbow is kept when its bend holds at least ``seed_size``
touches, it explains more touches than the two legs did, and the joint elbow fit on that split
is consistent with the noise (:func:`~tactile_opt.segmentation.relations.fit_elbow_pieces`);
the bend becomes a torus region and the legs keep their pieces' touches. A pair is tried again
only when one of its regions or the unexplained touches change.
"""

from __future__ import annotations

from itertools import combinations
from typing import TYPE_CHECKING

import numpy as np

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import fit
from tactile_opt.geometry import Cylinder, Torus
from tactile_opt.segmentation.joints import elbow_pieces, tangent_torus
from tactile_opt.segmentation.relations import RELATIONS, fit_elbow_pieces

if TYPE_CHECKING:
    from tactile_opt.segmentation.regions import Region, RegionSet

__all__ = ["BEND_GRID", "elbow_seeds", "tangent_bends"]

#: Bend radii tried between the smallest and the largest the legs allow (geometric grid).
BEND_GRID = 48
#: Smallest bend radius tried, in tube radii (a ring torus needs R > r).
_MIN_BEND = 1.02
_MEETING = next(r for r in RELATIONS if r.name == "intersecting-cylinders")


def tangent_bends(
    first: Cylinder, second: Cylinder, first_points: np.ndarray, second_points: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float, float] | None:
    """The family of bends tangent to both legs: ``(X, bisector, sin(φ/2), tan(φ/2))`` with
    the bend of radius ``R`` centred at ``X + bisector·R/sin(φ/2)`` (module docstring); None
    when the legs' directions towards their touches are (anti-)parallel."""
    n1, n2 = first.axis, second.axis
    w = first.point - second.point
    b = n1 @ n2
    den = 1.0 - b * b
    if den < 1e-9:
        return None
    s = (b * (n2 @ w) - n1 @ w) / den
    t = (n2 @ w - b * (n1 @ w)) / den
    x = 0.5 * ((first.point + s * n1) + (second.point + t * n2))
    d1 = n1 if float(np.mean((first_points - x) @ n1)) > 0 else -n1
    d2 = n2 if float(np.mean((second_points - x) @ n2)) > 0 else -n2
    phi = float(np.arccos(np.clip(d1 @ d2, -1.0, 1.0)))
    if not 1e-3 < phi < np.pi - 1e-3:
        return None
    bis = (d1 + d2) / np.linalg.norm(d1 + d2)
    return x, bis, float(np.sin(0.5 * phi)), float(np.tan(0.5 * phi))


def _piece_distances(
    legs: tuple[Cylinder, Cylinder], bend: Torus, pts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    piece = elbow_pieces(legs, bend, pts)
    d = np.empty(len(pts))
    for j, surface in enumerate((legs[0], bend, legs[1])):
        on = piece == j
        d[on] = surface.signed_distance(pts[on]) if on.any() else 0.0
    return piece, np.abs(d)


def _best_bend(
    legs: tuple[Cylinder, Cylinder], family: tuple, pts: np.ndarray, reach: float, gate: float
) -> tuple[Torus, np.ndarray, np.ndarray] | None:
    """The bend of the family explaining the most of ``pts`` within ``gate`` [m], its pieces
    and its distances; None if no bend radius fits between the legs' touches."""
    x, bis, sin_h, tan_h = family
    r = 0.5 * (legs[0].radius + legs[1].radius)
    lo, hi = _MIN_BEND * r, reach * tan_h  # the seams stay within the legs' touches
    if hi <= lo:
        return None
    axis = np.cross(*(leg.axis for leg in legs))
    axis /= np.linalg.norm(axis)
    best = None
    for radius in np.geomspace(lo, hi, BEND_GRID):
        bend = Torus(x + bis * radius / sin_h, axis, radius, r)
        piece, d = _piece_distances(legs, bend, pts)
        score = (int(np.sum(d <= gate)), -float(np.sum(np.minimum(d, gate) ** 2)))
        if best is None or score > best[0]:
            best = (score, bend, piece, d)
    assert best is not None
    return best[1], best[2], best[3]


def _try_pair(rs: RegionSet, a: Region, b: Region) -> bool:
    """Seed the elbow between the cylinder regions ``a`` and ``b`` if it wins (module
    docstring); whether it did."""
    st = rs.settings
    sigma, gate = st.sigma, st.gate_width
    ca, cb = a.fit.primitive, b.fit.primitive
    assert isinstance(ca, Cylinder) and isinstance(cb, Cylinder)
    if abs(ca.radius - cb.radius) > 3.0 * (np.hypot(a.fit.std["radius"], b.fit.std["radius"])
                                           + sigma):
        return False
    if not _MEETING.detect(a.fit, b.fit, sigma):
        return False
    pa, pb = rs.pts[a.indices], rs.pts[b.indices]
    family = tangent_bends(ca, cb, pa, pb)
    if family is None:
        return False
    x = family[0]
    # the farthest touch of the shorter leg from X along its axis: the seams lie within it
    reach = min(float(np.max(np.abs((p - x) @ c.axis))) for p, c in ((pa, ca), (pb, cb)))
    free = rs.unexplained()
    near = free[np.linalg.norm(rs.pts[free] - x, axis=1) <= reach + 2.0 * ca.radius]
    pool = np.concatenate([np.asarray(a.indices), np.asarray(b.indices), near]).astype(np.int64)
    pts = rs.pts[pool]
    found = _best_bend((ca, cb), family, pts, reach, gate)
    if found is None:
        return False
    bend, piece, d = found
    ok = d <= gate
    members = tuple(np.flatnonzero(ok & (piece == j)) for j in range(3))
    if len(members[1]) < st.seed_size or int(ok.sum()) <= len(a.indices) + len(b.indices):
        return False
    elbow = fit_elbow_pieces(pts, members, (ca, bend, cb), sigma)  # type: ignore[arg-type]
    if elbow is None:
        return False
    torus = elbow.joint.primitives[1]
    try:
        result = fit(pts[elbow.members[1]], "torus", sigma=sigma, initial=torus)
    except TactileOptError:
        return False
    if not result.converged:
        return False
    _apply(rs, (a, b), pool, elbow.members, result)
    return True


def _apply(rs: RegionSet, legs: tuple[Region, Region], pool: np.ndarray, members, result) -> None:
    """Give the legs their pieces' touches and make the bend's a new torus region."""
    rs.assign[pool] = -1
    for region, m in zip(legs, (members[0], members[2]), strict=True):
        region.indices = [int(i) for i in pool[m]]
        rs.assign[pool[m]] = region.id
        region.version += 1
    nid = rs.new_region(pool[members[1]], result)
    rs.regions[nid].history.append(f"elbow@{len(members[1])}")
    for rid in (legs[0].id, legs[1].id, nid):
        if rid in rs.regions:
            rs.settle(rs.regions[rid])


def _has_bend(rs: RegionSet, a: Region, b: Region) -> bool:
    sigma = rs.settings.sigma
    return any(
        r.fit.kind == "torus" and r.fit.converged
        and tangent_torus(a.fit, r.fit, sigma) and tangent_torus(b.fit, r.fit, sigma)
        for r in rs.regions.values()
    )


def elbow_seeds(rs: RegionSet) -> bool:
    """Seed the bend between every pair of cylinder regions that looks like an elbow's legs
    (module docstring); whether the map changed."""
    if "torus" not in rs.settings.kinds:
        return False
    changed = False
    free = tuple(rs.unexplained().tolist())
    cyls = sorted(rid for rid, r in rs.regions.items()
                  if r.fit.kind == "cylinder" and r.fit.converged)
    for ia, ib in combinations(cyls, 2):
        if ia not in rs.regions or ib not in rs.regions:
            continue
        a, b = rs.regions[ia], rs.regions[ib]
        if a.fit.kind != "cylinder" or b.fit.kind != "cylinder":
            continue
        key = ("elbow", ia, a.version, len(a.indices), ib, b.version, len(b.indices), free)
        if key in rs.tried or _has_bend(rs, a, b):
            continue
        rs.tried.add(key)
        if _try_pair(rs, a, b):
            changed = True
            free = tuple(rs.unexplained().tolist())
    return changed
