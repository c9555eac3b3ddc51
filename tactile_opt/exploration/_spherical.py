"""The global (non-convex) Best Cone method on the unit sphere (numpy; scipy.spatial lazily).

Problem. Given unit directions ``u_i`` (rows of ``U``) and an admissible spherical cap
``C = {N : a·N >= cos β}`` (or the whole sphere), find

    N* = argmin_{N in S² ∩ C}  g(N),     g(N) = max_i u_i·N,

i.e. the direction whose smallest angle to the ``u_i`` is largest (``half_angle = arccos g``).

Exactness. ``g`` is the support function of the hull ``K`` of the ``u_i``. At a minimiser the
set of active terms (and possibly the cap boundary) determines the point, so ``N*`` is one of a
finite list of candidates, each an exact formula:

* a Voronoi vertex (three or more equidistant directions): the outward normal of a facet of
  ``K``; every facet normal ``n`` satisfies ``u·n <= d_f`` for all ``u`` (empty circle);
* an interior point of a Voronoi edge between Delaunay neighbours ``i, j`` (a hull edge): the
  minimiser of ``u_i·N`` on their bisector, ``-(u_i + u_j) / |u_i + u_j|``;
* a single direction's antipode ``-u_i`` (only optimal when all directions coincide);
* with a cap: the boundary point farthest from one ``u_i``, and the intersections of a
  Delaunay edge's bisector with the boundary circle (plus the cap axis as a feasible fallback).

Every candidate ``x`` carries a lower bound ``s(x) <= g(x)`` (the value of the terms that
define it); candidates are evaluated in increasing ``s`` and the scan stops once ``s`` reaches
the best value found, which keeps the cost near-linear in practice.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.frames import orthonormal_frame

#: Two unit directions whose coordinates agree to this many decimals are one direction.
_DEDUP_DECIMALS = 12
#: |u_i + u_j| below this: the two directions are antipodal (their bisector is a great circle
#: on which both are at exactly 90°).
_ANTIPODAL = 1e-12
#: Relative smallest singular value of the centred directions below which they are coplanar
#: (on one circle of the sphere) and the hull is not full-dimensional.
_COPLANAR_RTOL = 1e-10
#: Slack on the cap constraint ``a·x >= cos β`` for candidates computed on its boundary
#: (a few ulps of the formulas that place them there).
_CAP_SLACK = 1e-12
#: Directions in the subset used to tighten the candidates' lower bounds before the full scan.
_PROBE_ROWS = 64
#: Number of most-active directions whose subsets are re-enumerated when polishing.
_POLISH_K = 8


@dataclass(frozen=True)
class Cap:
    """The admissible directions ``a·N >= cos β`` in the form the solvers use."""

    axis: FloatArray  # (3,) unit
    cos: float  # cos β
    sin: float  # sin β >= 0


def angles_to(directions: FloatArray, n: FloatArray) -> FloatArray:
    """Angles [rad] between unit ``n`` (3,) and each row of ``directions`` (M, 3).

    ``atan2(|n × u|, n·u)`` is accurate at all angles (``arccos`` is not near 0 and π).
    """
    cross = np.cross(directions, n)
    return np.arctan2(np.linalg.norm(cross, axis=1), directions @ n)


def distinct_directions(u: FloatArray) -> FloatArray:
    """The distinct rows of ``u`` (M, 3), duplicates removed at ~1e-12."""
    if len(u) == 0:
        return u
    rows = np.ascontiguousarray(np.round(u, _DEDUP_DECIMALS) + 0.0)  # + 0.0: -0.0 -> 0.0
    _, first = np.unique(rows.view(np.dtype((np.void, 24))).ravel(), return_index=True)
    return u[np.sort(first)]


def _normalise_rows(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    norm = np.linalg.norm(x, axis=1)
    ok = norm > _ANTIPODAL
    return x[ok] / norm[ok, None], ok


class _Candidates:
    """Accumulates candidate directions with their lower bounds ``s <= g``."""

    def __init__(self) -> None:
        self.dirs: list[FloatArray] = []
        self.lows: list[FloatArray] = []

    def add(self, dirs: FloatArray, lows: FloatArray) -> None:
        if len(dirs):
            self.dirs.append(np.asarray(dirs, dtype=float).reshape(-1, 3))
            self.lows.append(np.asarray(lows, dtype=float).reshape(-1))

    def arrays(self) -> tuple[FloatArray, FloatArray]:
        if not self.dirs:
            return np.empty((0, 3)), np.empty(0)
        return np.concatenate(self.dirs), np.concatenate(self.lows)


def _add_pair_candidates(
    cands: _Candidates, d: FloatArray, pairs: FloatArray, cap: Cap | None
) -> None:
    """Bisector minima of Delaunay pairs, and their bisectors' crossings of the cap boundary."""
    if len(pairs) == 0:
        return
    ui, uj = d[pairs[:, 0]], d[pairs[:, 1]]
    s = ui + uj
    norm = np.linalg.norm(s, axis=1)
    ok = norm > _ANTIPODAL
    cands.add(-s[ok] / norm[ok, None], -0.5 * norm[ok])
    if np.any(~ok):
        # antipodal pair: on the great circle ⊥ u_i both are at 90°; take its point nearest
        # the cap axis (or any point of it without a cap)
        axis = cap.axis if cap is not None else np.array([0.0, 0.0, 1.0])
        for u in ui[~ok]:
            p = axis - (axis @ u) * u
            if np.linalg.norm(p) <= _ANTIPODAL:
                p = orthonormal_frame(u)[0]
            cands.add(p / np.linalg.norm(p), np.zeros(1))
    if cap is None:
        return
    # bisector plane m·x = 0 with m = u_i - u_j, circle a·x = cos β, |x| = 1
    m, ok_m = _normalise_rows(ui - uj)
    ui_m = ui[ok_m]
    c = m @ cap.axis
    one_minus = 1.0 - c * c
    line = np.cross(cap.axis, m)
    good = one_minus > _ANTIPODAL
    alpha = cap.cos / np.where(good, one_minus, 1.0)
    p0 = alpha[:, None] * (cap.axis[None, :] - c[:, None] * m)
    h2 = 1.0 - np.einsum("ij,ij->i", p0, p0)
    good &= h2 >= 0.0
    if not np.any(good):
        return
    h = np.sqrt(np.maximum(h2[good], 0.0) / one_minus[good])
    p0, line, ug = p0[good], line[good], ui_m[good]
    for sign in (1.0, -1.0):
        x = p0 + sign * h[:, None] * line
        x /= np.linalg.norm(x, axis=1, keepdims=True)
        cands.add(x, np.einsum("ij,ij->i", ug, x))


def _add_boundary_points(cands: _Candidates, d: FloatArray, cap: Cap) -> None:
    """For each direction, the point of the cap boundary farthest from it, and the axis."""
    perp = d - (d @ cap.axis)[:, None] * cap.axis[None, :]
    norm = np.linalg.norm(perp, axis=1)
    w = np.empty_like(perp)
    ok = norm > _ANTIPODAL
    w[ok] = -perp[ok] / norm[ok, None]
    w[~ok] = orthonormal_frame(cap.axis)[0]  # u ∥ axis: the whole circle is equidistant
    x = cap.cos * cap.axis[None, :] + cap.sin * w
    cands.add(x, np.einsum("ij,ij->i", d, x))
    cands.add(cap.axis[None, :], -np.ones(1))


def _add_triple_normals(cands: _Candidates, d: FloatArray, triples: FloatArray) -> None:
    """Both circumcentres of each triple (the two normals of the plane through it)."""
    if len(triples) == 0:
        return
    a, b, c = d[triples[:, 0]], d[triples[:, 1]], d[triples[:, 2]]
    n, ok = _normalise_rows(np.cross(b - a, c - a))
    a = a[ok]
    for sign in (1.0, -1.0):
        cands.add(sign * n, np.einsum("ij,ij->i", a, sign * n))


def _hull_candidates(d: FloatArray, cands: _Candidates) -> FloatArray | None:
    """Facet normals of the hull of ``d`` (Voronoi vertices); returns the Delaunay edges, or
    ``None`` if qhull cannot build a full-dimensional hull."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(d)
    except (QhullError, ValueError):
        return None
    simp = hull.simplices
    a, b, c = d[simp[:, 0]], d[simp[:, 1]], d[simp[:, 2]]
    n = np.cross(b - a, c - a)
    # orient outward with qhull's normals, then normalise (recomputed for accuracy)
    n *= np.sign(np.einsum("ij,ij->i", n, hull.equations[:, :3]))[:, None]
    n, ok = _normalise_rows(n)
    lows = np.maximum.reduce([np.einsum("ij,ij->i", v[ok], n) for v in (a, b, c)])
    cands.add(n, lows)
    edges = np.concatenate([simp[:, [0, 1]], simp[:, [1, 2]], simp[:, [0, 2]]])
    edges = np.sort(edges, axis=1)
    keys = np.unique(edges[:, 0] * len(d) + edges[:, 1])
    return np.column_stack([keys // len(d), keys % len(d)])


def _circle_structure(d: FloatArray) -> tuple[FloatArray, FloatArray]:
    """For directions on one circle of the sphere: its two poles and the consecutive pairs."""
    centred = d - d.mean(axis=0)
    n = np.linalg.svd(centred)[2][2]
    e1, e2 = orthonormal_frame(n)
    order = np.argsort(np.arctan2(d @ e2, d @ e1))
    pairs = np.column_stack([order, np.roll(order, -1)])
    return np.stack([n, -n]), pairs


def _best_of(
    u: FloatArray, dirs: FloatArray, lows: FloatArray, cap: Cap | None
) -> tuple[FloatArray, float]:
    """The admissible candidate with the smallest ``g``, evaluated in order of ``lows``."""
    if cap is not None:
        keep = dirs @ cap.axis >= cap.cos - _CAP_SLACK
        dirs, lows = dirs[keep], lows[keep]
    if len(dirs) == 0:
        raise AssertionError("no admissible candidate: the cap axis is always one")
    if len(u) > 2 * _PROBE_ROWS:
        # tighten the bounds cheaply: g(x) >= max over a subset of the directions
        probe = u[:: len(u) // _PROBE_ROWS]
        lows = np.maximum(lows, (dirs @ probe.T).max(axis=1))
    order = np.argsort(lows, kind="stable")
    best_val, best = np.inf, dirs[order[0]]
    start, chunk = 0, 32
    while start < len(order):
        if lows[order[start]] >= best_val:
            break
        idx = order[start : start + chunk]
        vals = (dirs[idx] @ u.T).max(axis=1)
        j = int(np.argmin(vals))
        if vals[j] < best_val:
            best_val, best = float(vals[j]), dirs[idx[j]]
        start += chunk
        chunk *= 2
    return best, best_val


def polish(u: FloatArray, n0: FloatArray, cap: Cap | None) -> FloatArray:
    """Re-solve exactly on the most active directions at ``n0`` and keep the best point.

    The ``_POLISH_K`` directions closest to ``n0`` contain the active set of a nearby optimum;
    every exact candidate built from their pairs and triples (and the cap) is evaluated
    against all of ``u``. Returns ``n0`` (moved into the cap if a solver left it just
    outside) if nothing beats it.
    """
    if cap is not None and n0 @ cap.axis < cap.cos:
        perp = n0 - (n0 @ cap.axis) * cap.axis
        norm = float(np.linalg.norm(perp))
        w = perp / norm if norm > _ANTIPODAL else orthonormal_frame(cap.axis)[0]
        n0 = cap.cos * cap.axis + cap.sin * w
    g0 = float((u @ n0).max())
    k = min(_POLISH_K, len(u))
    top = np.argsort(-(u @ n0))[:k]
    cands = _Candidates()
    cands.add(n0[None, :], np.array([-np.inf]))
    sub = u[top]
    cands.add(-sub, -np.ones(k))
    idx = np.arange(k)
    if k >= 2:
        _add_pair_candidates(cands, sub, np.array(list(itertools.combinations(idx, 2))), cap)
    if k >= 3:
        _add_triple_normals(cands, sub, np.array(list(itertools.combinations(idx, 3))))
    if cap is not None:
        _add_boundary_points(cands, sub, cap)
    dirs, lows = cands.arrays()
    best, val = _best_of(u, dirs, lows, cap)
    return best if val < g0 else n0


def solve_global(u: FloatArray, cap: Cap | None) -> FloatArray:
    """The exact minimiser of ``max_i u_i·N`` over unit ``N`` in ``cap`` (any configuration).

    Parameters
    ----------
    u : (M, 3) ndarray
        Unit directions, ``M >= 1``.
    cap : Cap or None
        Admissible cap (``None``: the whole sphere).

    Returns
    -------
    (3,) ndarray
        A unit optimal direction.
    """
    d = distinct_directions(u)
    cands = _Candidates()
    if len(d) == 1:
        cands.add(-d, -np.ones(1))
        pairs = np.empty((0, 2), dtype=int)
    elif len(d) == 2:
        pairs = np.array([[0, 1]])
    else:
        sv = np.linalg.svd(d - d.mean(axis=0), compute_uv=False)
        pairs = None
        if sv[2] > _COPLANAR_RTOL * sv[0]:
            pairs = _hull_candidates(d, cands)
        if pairs is None:  # on one circle, or qhull gave up on a near-flat set
            poles, pairs = _circle_structure(d)
            cands.add(poles, (d @ poles.T).min(axis=0))
    _add_pair_candidates(cands, d, pairs, cap)
    if cap is not None:
        _add_boundary_points(cands, d, cap)
    dirs, lows = cands.arrays()
    best, _ = _best_of(d, dirs, lows, cap)
    return polish(u, best, cap)
