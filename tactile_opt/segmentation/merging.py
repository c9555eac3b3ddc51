"""Merging regions that one surface explains.

Two regions are *candidates* when one's fit explains ``merge_overlap`` of the other's points,
or when they are the same kind and size (every dimension within ``merge_size_z`` combined
standard deviations plus σ; worth a union fit even when far apart: two stretches of one
bore). The union is fitted from each region's fit; it may release up to ``merge_release`` of
the points, must pass the χ² test and, for two kinds, must beat the two fits on BIC
(:func:`union_wins`). The older (smaller) id is kept.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, bic, fit
from tactile_opt.segmentation.seeds import _robust_inliers, consistent

if TYPE_CHECKING:
    from tactile_opt.segmentation.regions import Region, RegionSet

#: Refits of a union that takes back the claimed points it explains (:func:`_union_without`).
_TAKE_BACK_ROUNDS = 2

__all__ = [
    "apply_merge",
    "merge_all",
    "merge_around",
    "merge_candidates",
    "try_merge",
    "union_wins",
]


def merge_candidates(rs: RegionSet, a: Region, b: Region) -> bool:
    """Whether a union fit of regions ``a`` and ``b`` is worth trying (module docstring)."""
    s = rs.settings
    if a.fit.kind == b.fit.kind and a.fit.kind != "plane":
        da, db = a.fit.primitive.dimensions(), b.fit.primitive.dimensions()
        sa, sb = a.fit.std, b.fit.std
        if all(
            abs(da[k] - db[k]) <= s.merge_size_z * (np.hypot(sa[k], sb[k]) + s.sigma) for k in da
        ):
            return True  # same kind and size: worth a union fit even if far apart
    pa, pb = rs.pts[a.indices], rs.pts[b.indices]
    lim = s.gate_width
    fa = np.mean(np.abs(a.fit.primitive.signed_distance(pb)) <= lim)
    fb = np.mean(np.abs(b.fit.primitive.signed_distance(pa)) <= lim)
    return bool(max(fa, fb) >= s.merge_overlap)


def try_merge(rs: RegionSet, a: Region, b: Region) -> tuple[FitResult, list[int]] | None:
    """The union fit of two regions (and the points it keeps) if one surface explains
    them, allowing up to ``merge_release`` of the points to be released. Points that a third
    region's surface explains (:func:`_claimed`) may be released beyond that share: when no
    union holds with them, it is fitted without them first (from each region's fit and from
    the automatic start of each kind) and takes back those it explains."""
    s = rs.settings
    idx = np.asarray(a.indices + b.indices)
    lim = s.gate_width
    best: tuple[FitResult, list[int]] | None = None
    claimed = _claimed(rs, idx, (a.id, b.id))
    least = int(np.ceil((1.0 - s.merge_release) * (idx.size - claimed.sum())))
    starts: list[tuple[str, FitResult | None, bool]] = [(a.fit.kind, a.fit, False),
                                                       (b.fit.kind, b.fit, False)]
    if claimed.any() and (~claimed).sum() > max(a.fit.dof, b.fit.dof):
        kinds = dict.fromkeys((a.fit.kind, b.fit.kind))
        starts += [(a.fit.kind, a.fit, True), (b.fit.kind, b.fit, True),
                   *((k, None, True) for k in kinds)]
    for kind, start, unclaimed in starts:
        if unclaimed and best is not None:
            break  # the union holds with the claimed points in it: nothing to release
        try:
            if unclaimed:
                res, keep = _union_without(rs, idx, claimed, kind, start)
            else:
                keep = idx
                res = fit(rs.pts[keep], kind, sigma=s.sigma, initial=start)
            out = np.abs(res.residuals) > lim
            if out.any() and out.mean() <= s.merge_release:
                keep = keep[~out]
                res = fit(rs.pts[keep], kind, sigma=s.sigma, initial=res)
            if not consistent(res, s.sigma, keep.size - res.dof):
                # a touch of another wall pulls the union fit: let the majority win
                robust = _robust_inliers(rs.pts[idx], kind, s.sigma, res, res.dof + 1, least)
                if robust is not None:
                    res, keep = robust[0], idx[robust[1]]
        except TactileOptError:
            continue
        if not consistent(res, s.sigma, keep.size - res.dof):
            continue
        released = ~np.isin(idx, keep)
        if (released & ~claimed).sum() > s.merge_release * idx.size:
            continue
        if a.fit.kind != b.fit.kind and not union_wins(rs, a, b, res, idx.size - keep.size):
            continue
        if best is None or (keep.size, -bic(res, s.sigma)) > (
            len(best[1]), -bic(best[0], s.sigma)
        ):
            best = (res, [int(i) for i in keep])
    return best


def _union_without(
    rs: RegionSet, idx: np.ndarray, claimed: np.ndarray, kind: str, start: FitResult | None
) -> tuple[FitResult, np.ndarray]:
    """The union of ``idx`` fitted without its ``claimed`` points (from ``start``, or the
    automatic start when None), then with those within the gate of the fit, twice: the fit and
    the points it keeps."""
    s = rs.settings
    keep = idx[~claimed]
    res = fit(rs.pts[keep], kind, sigma=s.sigma, initial=start)
    for _ in range(_TAKE_BACK_ROUNDS):
        near = np.abs(res.primitive.signed_distance(rs.pts[idx])) <= s.gate_width
        back = idx[near | ~claimed]
        if np.array_equal(back, keep):
            break
        keep = back
        res = fit(rs.pts[keep], kind, sigma=s.sigma, initial=res)
    return res, keep


def _claimed(rs: RegionSet, idx: np.ndarray, pair: tuple[int, int]) -> np.ndarray:
    """Which of the points ``idx`` another region's surface (not one of ``pair``) explains
    within the gate, shape (len(idx),) bool: a union may release them to that wall."""
    out = np.zeros(idx.size, dtype=bool)
    for rid, r in rs.regions.items():
        if rid not in pair:
            out |= np.abs(r.fit.primitive.signed_distance(rs.pts[idx])) <= rs.settings.gate_width
    return out


def union_wins(rs: RegionSet, a: Region, b: Region, res: FitResult, released: int) -> bool:
    """BIC of the union fit (a released point costs ``gate²``) against the two regions'
    fits: two kinds near a tangency each explain the other's points within the noise, so
    the χ² test alone would merge a sphere cap back into its cylinder."""
    s = rs.settings
    s2 = s.sigma**2
    n = len(a.indices) + len(b.indices)
    union = res.cost / s2 + released * s.gate**2 + res.dof * np.log(n)
    apart = (a.fit.cost + b.fit.cost) / s2 + (a.fit.dof + b.fit.dof) * np.log(n)
    return bool(union <= apart)


def apply_merge(rs: RegionSet, a: Region, b: Region, res: FitResult, kept: list[int]) -> int:
    """Replace regions ``a`` and ``b`` by their union fit (the older id is kept)."""
    keep, drop = (a, b) if a.id < b.id else (b, a)
    rs.assign[np.asarray(keep.indices + drop.indices)] = -1
    keep.indices = kept
    keep.fit = res
    keep.selected_at = max(keep.selected_at, drop.selected_at)
    keep.version += 1
    keep.history.append(f"merged {drop.id}")
    rs.assign[np.asarray(kept)] = keep.id
    del rs.regions[drop.id]
    return keep.id


def merge_around(rs: RegionSet, rid: int) -> None:
    """Merge region ``rid`` with every candidate that one surface explains with it."""
    merged = True
    while merged and rid in rs.regions:
        merged = False
        a = rs.regions[rid]
        for oid in sorted(rs.regions):
            if oid == rid:
                continue
            b = rs.regions[oid]
            if not merge_candidates(rs, a, b):
                continue
            merged_fit = try_merge(rs, a, b)
            if merged_fit is None:
                continue
            rid = apply_merge(rs, a, b, *merged_fit)
            merged = True
            break


def merge_all(rs: RegionSet) -> bool:
    """Consolidation pass: try the union fit of every pair of the same kind (and of the
    pairs :func:`merge_candidates` proposes), not only pairs of compatible size."""
    changed = False
    merged = True
    while merged:
        merged = False
        ids = sorted(rs.regions)
        for i, ia in enumerate(ids):
            for ib in ids[i + 1:]:
                a, b = rs.regions[ia], rs.regions[ib]
                key = (ia, a.version, len(a.indices), ib, b.version, len(b.indices))
                if key in rs.tried:
                    continue
                if a.fit.kind != b.fit.kind and not merge_candidates(rs, a, b):
                    continue
                merged_fit = try_merge(rs, a, b)
                if merged_fit is None:
                    rs.tried.add(key)
                    continue
                rid = apply_merge(rs, a, b, *merged_fit)
                rs.update(rid)
                merged = changed = True
                break
            if merged:
                break
    return changed
