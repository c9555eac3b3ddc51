"""The CSG event walk: the first change of a solid's membership along a path (numpy only).

Every leaf's exact crossings with the path are merged in order; each leaf's membership is
evaluated once inside each of its own crossing intervals, and the solid's boolean tree on every
merged interval. The first crossing at which the solid's membership changes is the hit.

Merging coincident crossings
----------------------------
Pieces of a free space united or intersected on a shared face (a pipe section ``pipe & cut``
next to ``cone & ~cut``), a start point on a wall, or a path grazing a seam give crossings of
different leaves that coincide up to rounding. The interval between them is then decided by
rounding alone, and would report a wall where the free space continues. So, before any wall is
reported, **intervals thinner than a tolerance are merged away**:

* the tolerance is ``tol = MERGE_TOL · L`` metres, with ``L = max(1 m, the largest coordinate
  or radius of any leaf, the largest coordinate of the path's start)`` — about 1 nm for the
  metre-sized bores here, six orders of magnitude above the rounding of the roots and six
  below the probe's 1 mm noise;
* an interval is *thin* when its length along the path is at most ``tol``, or at most
  ``SLIVER_FACTOR · tol`` with its midpoint within ``tol`` of a wall that bounds it (a path
  grazing a wall, or through a sliver between two): there the membership is decided by
  rounding;
* a thin interval takes the membership of the interval after it, so a cluster of crossings
  acts as one: it is a hit only if the membership before the cluster differs from the
  membership after it, and the reported wall is the first crossing of the cluster whose leaf
  alone makes that difference (its normal is signed from that leaf's state before the cluster);
* the first interval, from the start to the first crossing, is merged the same way: a start
  within ``tol`` of a wall is classified by the side the path enters, and crossings within
  ``tol`` of the start are never reported;
* crossings up to ``tol`` past ``hi`` are searched so that a seam at the end of the path
  merges too, and the state after a leaf's last crossing is sampled at least
  ``SLIVER_FACTOR · tol`` past it (a path ending along a wall it grazes, such as a full turn
  back to a start on the wall, is not classified by rounding); hits are reported only within
  ``(lo, hi]``.

A tangent touch of one leaf (a double root, or two roots closer than ``tol``) is the same rule
applied to a single leaf: it changes nothing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry._paths import ArcBundle, RayBundle

if TYPE_CHECKING:
    from tactile_opt.geometry.csg import Leaf, Solid

__all__ = ["MERGE_TOL", "SLIVER_FACTOR", "first_crossing", "merge_tolerance"]

#: Merge tolerance relative to the geometry's length scale ``L`` (see the module docstring).
MERGE_TOL = 1e-9
#: Thin intervals up to this many tolerances long are merged when their midpoint lies within
#: the tolerance of both bounding walls (a grazing sliver).
SLIVER_FACTOR = 1e3

Path = RayBundle | ArcBundle
Crossing = tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray]


def surface_scale(surface: object) -> float:
    """Largest coordinate or dimension of a leaf's surface [m] (a perturbed wall adds its
    displacement bound)."""
    base = getattr(surface, "base", surface)
    params = np.abs(np.asarray(base.to_params(), dtype=float))  # type: ignore[attr-defined]
    return float(np.max(params)) + float(getattr(surface, "bound", 0.0))


def merge_tolerance(solid: Solid, starts: FloatArray) -> FloatArray:
    """The merge tolerance ``tol`` [m] of each path (see the module docstring), shape (N,)."""
    scale = np.maximum(solid._length_scale, np.max(np.abs(starts), axis=1, initial=0.0))
    return MERGE_TOL * np.maximum(scale, 1.0)


def first_crossing(solid: Solid, path: Path, lo: FloatArray, hi: FloatArray) -> Crossing:
    """The first parameter in ``(lo, hi]`` where the solid's membership changes, after merging.

    Returns ``(hit (N,), s (N,), points (N, 3), normals (N, 3), leaf_index (N,))``, with
    ``inf`` / NaN / -1 where there is no hit.
    """
    leaves = solid.leaves
    n = path.n
    tol = merge_tolerance(solid, path.point(np.arange(n), lo))
    reach = hi + tol / path.speed
    roots = [lf._path_roots(path, lo, reach) for lf in leaves]
    clear = SLIVER_FACTOR * tol / path.speed
    states = [
        _interval_states(lf, path, r, lo, reach, clear) for lf, r in zip(leaves, roots, strict=True)
    ]
    all_roots = np.concatenate(roots, axis=1)
    if all_roots.shape[1] == 0:
        return _no_hits(n)
    owner_row = np.concatenate([np.full(r.shape[1], k) for k, r in enumerate(roots)])
    order = np.argsort(all_roots, axis=1, kind="stable")
    ts = np.take_along_axis(all_roots, order, axis=1)
    owner = owner_row[order]
    zeros = np.zeros((n, 1), dtype=np.intp)
    cols = np.stack(
        [
            np.take_along_axis(st, np.concatenate([zeros, np.cumsum(owner == k, axis=1)], 1), 1)
            for k, st in enumerate(states)
        ]
    )  # (K, n, m + 1): leaf k's state after each merged crossing
    real = _real_columns(leaves, path, lo, ts, owner, tol)
    nxt = _next_real(real)
    if not real.all():  # the common case has no thin interval: nothing to merge
        cols = np.take_along_axis(cols, np.broadcast_to(nxt, cols.shape), axis=2)
    solid_cols = solid._compose(iter(cols), _bool_ops())
    change = (solid_cols[:, 1:] != solid_cols[:, :-1]) & np.isfinite(ts) & (ts <= hi[:, None])
    hit = change.any(axis=1)
    rows = np.nonzero(hit)[0]
    s = np.full(n, np.inf)
    idx = np.full(n, -1)
    pts = np.full((n, 3), np.nan)
    nrm = np.full((n, 3), np.nan)
    if rows.size:
        first = np.argmax(change, axis=1)[rows]
        end = nxt[rows, first + 1]  # the real interval after the cluster
        chosen, sign = _cluster_wall(solid, cols, solid_cols, ts, owner, rows, first, end, hi)
        s[rows] = ts[rows, chosen]
        idx[rows] = owner[rows, chosen]
        p = path.point(rows, s[rows])
        pts[rows] = p
        for k, lf in enumerate(leaves):
            sel = idx[rows] == k
            if np.any(sel):
                nrm[rows[sel]] = sign[sel, None] * lf.surface._normal(p[sel])
    return hit, s, pts, nrm, idx


def _no_hits(n: int) -> Crossing:
    nan3 = np.full((n, 3), np.nan)
    return np.zeros(n, dtype=bool), np.full(n, np.inf), nan3, nan3.copy(), np.full(n, -1)


def _bool_ops():  # late import: csg imports this module
    from tactile_opt.geometry.csg import _BOOL

    return _BOOL


def _cluster_wall(
    solid: Solid,
    cols: np.ndarray,
    solid_cols: np.ndarray,
    ts: FloatArray,
    owner: np.ndarray,
    rows: np.ndarray,
    first: np.ndarray,
    end: np.ndarray,
    hi: FloatArray,
) -> tuple[np.ndarray, FloatArray]:
    """For each hit row, the crossing of its cluster (``first .. end - 1``) to report: the
    first one whose leaf alone changes the solid (else ``first``), and the normal's sign."""
    n_leaves = cols.shape[0]
    before = cols[:, rows, first]  # (K, R)
    after = cols[:, rows, first + 1]  # backfilled: the state after the cluster
    solid_before = solid_cols[rows, first]
    size = end - first
    chosen = first.copy()
    found = size <= 1
    m = ts.shape[1]
    leaf_ids = np.arange(n_leaves)[:, None]
    for q in range(1 if found.all() else int(size.max())):
        i = np.minimum(first + q, m - 1)
        valid = ~found & (q < size) & np.isfinite(ts[rows, i]) & (ts[rows, i] <= hi[rows])
        if not valid.any():
            continue
        trial = np.where(leaf_ids == owner[rows, i][None, :], after, before)
        flips = solid._compose(iter(trial), _bool_ops()) != solid_before
        take = valid & flips
        chosen[take] = i[take]
        found |= take
    k = owner[rows, chosen]
    leaf_before = before[k, np.arange(rows.size)]
    return chosen, np.where(leaf_before == solid_before, 1.0, -1.0)


def _real_columns(
    leaves: tuple[Leaf, ...],
    path: Path,
    lo: FloatArray,
    ts: FloatArray,
    owner: np.ndarray,
    tol: FloatArray,
) -> np.ndarray:
    """Mask of the merged intervals that are not thin, shape (N, M + 1).

    Column ``c < M`` is the interval ending at crossing ``c`` (column 0 starts at ``lo``);
    column ``M`` (after the last crossing) is always real.
    """
    n = ts.shape[0]
    left = np.concatenate([lo[:, None], ts[:, :-1]], axis=1)
    finite = np.isfinite(ts)
    with np.errstate(invalid="ignore"):
        length = np.where(finite, (ts - left) * path.speed[:, None], np.inf)
    thin = length <= tol[:, None]
    cand = finite & ~thin & (length <= SLIVER_FACTOR * tol[:, None])
    if cand.any():
        r, c = np.nonzero(cand)
        p = path.point(r, 0.5 * (left[r, c] + ts[r, c]))
        near = np.abs(_leaf_values(leaves, owner[r, c], p)) <= tol[r]
        prev = np.abs(_leaf_values(leaves, owner[r, np.maximum(c - 1, 0)], p)) <= tol[r]
        near |= (c > 0) & prev
        thin[r[near], c[near]] = True
    return np.concatenate([~thin, np.ones((n, 1), dtype=bool)], axis=1)


def _next_real(real: np.ndarray) -> np.ndarray:
    """For each column, the index of the first real column at or after it, shape (N, M + 1)."""
    width = real.shape[1]
    idx = np.where(real, np.arange(width), width)
    return np.minimum.accumulate(idx[:, ::-1], axis=1)[:, ::-1]


def _leaf_values(leaves: tuple[Leaf, ...], which: np.ndarray, points: FloatArray) -> FloatArray:
    out = np.empty(points.shape[0])
    for k in np.unique(which):
        sel = which == k
        out[sel] = leaves[int(k)].surface._signed_distance(points[sel])
    return out


def subpath(path: Path, sel: np.ndarray) -> Path:
    """The rows ``sel`` of a path."""
    if isinstance(path, RayBundle):
        return RayBundle(path.origins[sel], path.directions[sel])
    return ArcBundle(path.centers[sel], path.e1[sel], path.e2[sel], path.radius[sel])


def _interval_states(
    lf: Leaf,
    path: Path,
    roots: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    clear: FloatArray,
) -> np.ndarray:
    """Membership of ``lf`` inside each of its own crossing intervals, shape (N, M + 1).

    Column ``i`` is the state after the leaf's ``i``-th crossing (column 0: just after ``lo``),
    evaluated at the interval's midpoint; the interval after the last crossing is sampled
    half-way to ``hi``, but at least ``clear`` (N,) past the crossing (so that a path ending
    along a wall it grazes is not classified by rounding), and 1 unit beyond the crossing when
    ``hi`` is infinite. A zero-length interval (a double root) inherits the state before it, so
    tangency changes nothing.
    """
    n, m = roots.shape
    start = np.concatenate([lo[:, None], roots], axis=1)  # (n, m + 1)
    nxt = np.concatenate([roots, np.full((n, 1), np.inf)], axis=1)
    start_ok = np.isfinite(start)
    next_ok = np.isfinite(nxt)
    hi_col = np.broadcast_to(hi[:, None], start.shape)
    b = np.where(start_ok, start, 0.0)
    e = np.where(next_ok, nxt, 0.0)
    hi_fin = np.isfinite(hi_col)
    half = np.maximum(0.5 * (b + np.where(hi_fin, hi_col, 0.0)), b + clear[:, None])
    tail = np.where(hi_fin, half, b + 1.0)
    s = np.where(next_ok, 0.5 * (b + e), tail)
    s = np.where(start_ok, s, lo[:, None])
    rows = np.repeat(np.arange(n), m + 1)
    inside = lf._inside(path.point(rows, s.ravel())).reshape(n, m + 1)
    if m:
        # column i (1 <= i < m) spans roots i-1 .. i: zero length when they coincide
        zero = np.zeros((n, m + 1), dtype=bool)
        zero[:, 1:m] = start_ok[:, 1:m] & (roots[:, 1:] == roots[:, :-1])
        for i in range(1, m):
            inside[:, i] = np.where(zero[:, i], inside[:, i - 1], inside[:, i])
    return inside
