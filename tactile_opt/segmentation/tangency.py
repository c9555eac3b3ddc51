"""A sphere tangent to the end of a cylinder: finding it in a cylinder's support, and which
side of the tangency circle a point is on.

A sphere of the cylinder's radius ``R`` centred on its axis at ``t0`` (the axial coordinate
``t = (x − p)·a``) is tangent to the cylinder along the circle ``t = t0``. Near that circle both
surfaces explain a touch: a cap touch at a height ``h`` below the circle is only ``h²/2R`` inside
the cylinder (within 3 mm for ``h`` up to 26 mm at ``R = 0.115 m``), so a cylinder grown along
the wall swallows the first ring of the cap and the sphere never gets a seed. The cap still
shows in the residuals: beyond ``t0`` they are one-signed and grow with ``h``. The split model
(the cylinder up to ``t0``, the tangent sphere beyond) has one parameter more than the cylinder
alone (``t0``; the side is discrete) and is chosen when it lowers ``Σ d²/σ²`` by ``min_gain``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry import Cylinder, Sphere

__all__ = ["TangentSplit", "axial_side", "tangent_split"]

#: Positions of the tangency circle tried in the gap between two consecutive points.
T0_STEPS = 9


@dataclass(frozen=True)
class TangentSplit:
    """The best split of a cylinder's support into the cylinder and a tangent sphere.

    Attributes
    ----------
    sphere : Sphere
        Tangent sphere: the cylinder's radius, centred on its axis at ``t0``.
    beyond : (N,) ndarray of bool
        Points beyond the tangency circle (``side · (t − t0) > 0``) that the sphere takes.
    extra : (M,) ndarray of bool
        Of the ``extra`` points (unexplained ones), those the sphere takes.
    gain : float
        Decrease of ``Σ d²/σ²`` over ``beyond`` from the cylinder to the sphere.
    side : int
        +1: the sphere closes the cylinder's ``+axis`` end; −1: its ``−axis`` end.
    """

    sphere: Sphere
    beyond: np.ndarray
    extra: np.ndarray
    gain: float
    side: int


def axial_side(points: FloatArray, cylinder: Cylinder, center: FloatArray) -> FloatArray:
    """Axial coordinate of ``points`` (N, 3) relative to ``center`` (3,) along the cylinder's
    axis, shape (N,) [m]: positive on the ``+axis`` side of the circle through ``center``."""
    return (np.asarray(points) - np.asarray(center)) @ cylinder.axis


def tangent_split(
    points: FloatArray,
    cylinder: Cylinder,
    sigma: float,
    *,
    refit: Callable[[np.ndarray], Cylinder] | None = None,
    extra: FloatArray | None = None,
    candidates: np.ndarray | None = None,
    min_points: int = 6,
    min_gain: float = 16.0,
    gate: float = 3.0,
) -> TangentSplit | None:
    """The tangent-sphere split of a cylinder's points with the largest gain, if any passes.

    For each side and each count ``k`` of outermost points (a coarse grid from ``min_points``
    to half the support), ``t0`` is tried at ``T0_STEPS`` positions between the ``k``-th and
    the next point (the sphere takes the ``k`` outermost, a gap may hide the circle), the cylinder
    is refitted on the points that stay (``refit``; a cap's first ring tilts and shifts the
    cylinder that swallowed it, so its residuals alone hide the cap), and the split's gain is
    ``[Σ_all d_cyl² − Σ_stay d_refit² − Σ_beyond d_sphere²] / σ²`` plus, for every extra point
    the sphere takes, ``gate² − d_sphere²/σ²``.

    Parameters
    ----------
    points : (N, 3) ndarray
        The cylinder's supporting points [m].
    cylinder : Cylinder
        Its fit.
    sigma : float
        Touch noise [m].
    refit : callable, optional
        ``refit(stay)`` with ``stay`` an (N,) bool mask returns the cylinder fitted on those
        points (default: no refit, the given cylinder).
    extra : (M, 3) ndarray, optional
        Points no primitive explains [m]; each costs ``gate²`` as an outlier, and the sphere
        takes those beyond the circle within ``gate·σ`` of it (the deeper part of the cap).
    candidates : (N,) ndarray of bool, optional
        Points the sphere may take (default all; e.g. those no other primitive explains).
    min_points : int
        Fewest points the sphere takes (its own beyond the circle and the extra ones).
    min_gain : float
        Least gain (the split has one parameter more; ``t0`` is the best of several, so this
        is well above ``ln N``).
    gate : float
        Every taken point must be within ``gate·σ`` of the sphere.

    Returns
    -------
    TangentSplit or None
    """
    pts = np.asarray(points, dtype=float)
    n = pts.shape[0]
    cand = np.ones(n, dtype=bool) if candidates is None else np.asarray(candidates, bool)
    if n < 2 * min_points or np.count_nonzero(cand) < min_points:
        return None
    a, p0 = cylinder.axis, cylinder.point
    ext = np.empty((0, 3)) if extra is None else np.asarray(extra, dtype=float).reshape(-1, 3)
    te = (ext - p0) @ a
    t = (pts - p0) @ a
    total = float(np.sum(cylinder.signed_distance(pts) ** 2)) / sigma**2
    best: TangentSplit | None = None
    for side in (1, -1):
        order = np.argsort(-side * t, kind="stable")  # the outermost points first
        for k in _counts(n, min_points, bool(ext.shape[0])):
            if k >= n:
                break
            lo, hi = t[order[k - 1]], t[order[k]]
            beyond = (side * (t - hi) > 0) & cand  # the k outermost (those it may take)
            takeable = np.count_nonzero(beyond) + np.count_nonzero(side * (te - lo) > 0)
            if not beyond.any() or takeable < min_points:
                continue
            cyl = cylinder if refit is None else refit(~beyond)
            stay = float(np.sum(cyl.signed_distance(pts[~beyond]) ** 2)) / sigma**2
            found = _circle_in_gap(
                pts, ext, cylinder, cyl, beyond, side, (lo, hi), total - stay,
                sigma=sigma, min_points=min_points, min_gain=min_gain, gate=gate,
            )
            if found is not None and (best is None or found.gain > best.gain):
                best = found
    return best


def _counts(n: int, min_points: int, with_extra: bool) -> list[int]:
    """Counts of outermost points the sphere may take: a coarse geometric grid up to half the
    support, from 1 when unexplained cap touches may make up the rest of ``min_points``."""
    first = 1 if with_extra else min_points
    return sorted({int(k) for k in np.geomspace(first, max(n // 2, min_points), 10)})


def _circle_in_gap(
    pts: FloatArray,
    ext: FloatArray,
    cylinder: Cylinder,
    cyl: Cylinder,
    beyond: np.ndarray,
    side: int,
    gap: tuple[float, float],
    base_gain: float,
    *,
    sigma: float,
    min_points: int,
    min_gain: float,
    gate: float,
) -> TangentSplit | None:
    """The best tangency circle at ``T0_STEPS`` positions in the gap ``(lo, hi)`` of axial
    coordinates (along ``cylinder``, the original fit) for the sphere taking ``beyond``;
    ``cyl`` is the cylinder refitted on the rest and ``base_gain`` the decrease of
    ``Σ d²/σ²`` from the original to the refit before the sphere's own cost."""
    a, p0 = cylinder.axis, cylinder.point
    ca = cyl.axis
    te = (ext - p0) @ a
    best: TangentSplit | None = None
    for t0 in np.linspace(gap[0], gap[1], T0_STEPS):  # the circle lies in the gap
        center = cyl.point + float((p0 + t0 * a - cyl.point) @ ca) * ca
        ds = np.linalg.norm(pts[beyond] - center, axis=1) - cyl.radius
        if np.any(np.abs(ds) > gate * sigma):
            continue
        dse = np.linalg.norm(ext - center, axis=1) - cyl.radius
        took = (side * (te - t0) > 0) & (np.abs(dse) <= gate * sigma)
        if np.count_nonzero(beyond) + np.count_nonzero(took) < min_points:
            continue
        gain = base_gain - float(np.sum(ds * ds)) / sigma**2
        gain += float(np.count_nonzero(took) * gate**2 - np.sum(dse[took] ** 2) / sigma**2)
        if gain >= min_gain and (best is None or gain > best.gain):
            best = TangentSplit(Sphere(center, cyl.radius), beyond, took, gain, side)
    return best
