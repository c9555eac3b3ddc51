"""Trial joins: a far touch that no gate explains may still join a region by a trial refit.

A touch beyond ``reach`` of a region's support fails the gate where the fit's extrapolation
is a few σ uncertain (a bore touched again far along its axis). It is claimed

* by a region of ``trial_support`` points when the refit with it is consistent
  (:func:`trial_region`), or
* together with other such unexplained touches by a seed-sized region (:func:`trial_group`;
  one far touch could bend a small patch's fit, two or more at different places cannot),

so that it joins its primitive instead of seeding a new one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, fit
from tactile_opt.fitting.prediction import prediction_std
from tactile_opt.segmentation.seeds import consistent

if TYPE_CHECKING:
    from tactile_opt.segmentation.regions import Region, RegionSet

__all__ = ["join_far", "trial_group", "trial_refit", "trial_region"]


def join_far(rs: RegionSet, idx: int) -> int | None:
    """The region that claims the stored point ``idx`` (no gate explains it) by a trial join,
    with the region's fit (and, for a group, the other claimed points) updated; or None.
    Point ``idx`` itself is left to the caller (:meth:`RegionSet.join`)."""
    trial = trial_region(rs, rs.pts[idx])
    if trial is not None:
        rid, res = trial
        rs.regions[rid].fit = res
        rs.regions[rid].version += 1
        return rid
    if rs.settings.group_support is None:
        return None
    group = trial_group(rs, idx)
    if group is None:
        return None
    gid, res, members = group
    region = rs.regions[gid]
    others = [int(i) for i in members if int(i) != idx]
    rs.assign[others] = gid
    region.indices.extend(others)
    region.fit = res
    region.version += 1
    return gid


def trial_region(rs: RegionSet, p: FloatArray) -> tuple[int, FitResult] | None:
    """The region that claims ``p`` by a trial refit, with the refit, or None.

    For a point no region's gate explains (typically a touch far along a bore from the
    touches that seeded it, where the fit's extrapolation is a few σ uncertain): every
    region of at least ``trial_support`` points whose predicted surface distance at ``p``
    has a standard deviation ``s <= trial_std·σ`` and agrees with it, ``|d| <= gate·√(σ² +
    s²)``, is refitted with ``p`` (warm-started); the refit must pass the χ² test with
    ``χ²/dof <= trial_chi2`` and explain every member and ``p`` within ``gate·σ``. Among
    several, the one with the smallest normalised ``|d|/√(σ² + s²)`` wins. Smaller or less
    certain regions are not tried: a seed-sized patch bends to fit any far point.

    The test is as wide as the prediction is uncertain: 0.4–0.7 m beyond a 16-touch
    stretch of a 0.115 m bore (``s`` ≈ 3–5σ) a touch 8 mm off the surface can still be
    claimed (``tests/segmentation/test_trial_joins.py`` measures it; the refit's checks
    hardly ever refuse a point inside the band). Such a point is consistent with what
    the fit knows there; its release later (``release_factor``) is what removes it if the
    refit disagrees.
    """
    s = rs.settings
    best: tuple[float, int, FitResult] | None = None
    wide = s.gate_width * np.hypot(1.0, s.trial_std)
    dist = {
        rid: abs(float(r.fit.primitive.signed_distance(p[None, :])[0]))
        for rid, r in rs.regions.items()
    }
    if s.trial_unambiguous and sum(d <= wide for d in dist.values()) > 1:
        return None  # near two surfaces (a seam): leave it to the gate and the seeds
    for rid, region in rs.regions.items():
        if len(region.indices) < s.trial_support:
            continue
        d = dist[rid]
        if d > wide:
            continue
        std = float(prediction_std(region.fit, p[None, :])[0])
        if not (std <= s.trial_std * s.sigma and d <= s.gate * np.hypot(s.sigma, std)):
            continue
        res = trial_refit(rs, region, p[None, :])
        if res is None:
            continue
        z = d / float(np.hypot(s.sigma, std))
        if best is None or z < best[0]:
            best = (z, rid, res)
    return None if best is None else (best[1], best[2])


def trial_refit(rs: RegionSet, region: Region, extra: FloatArray) -> FitResult | None:
    """The warm refit of ``region`` with the points ``extra`` (K, 3), if it passes the
    trial joins' test: χ² consistent with χ²/dof at most ``trial_chi2`` and every member
    and new point within ``gate·σ``; None otherwise (or if the fit fails)."""
    s = rs.settings
    pts = np.vstack([rs.pts[region.indices], extra])
    try:
        res = fit(pts, region.fit.kind, sigma=s.sigma, initial=region.fit)
    except TactileOptError:
        return None
    dof = pts.shape[0] - res.dof
    if not consistent(res, s.sigma, dof) or res.cost > s.trial_chi2 * dof * s.sigma**2:
        return None
    if float(np.max(np.abs(res.primitive.signed_distance(pts)))) > s.gate_width:
        return None
    return res


def trial_group(rs: RegionSet, idx: int) -> tuple[int, FitResult, np.ndarray] | None:
    """A region that claims point ``idx`` together with other unexplained points by a
    trial refit: ``(region id, refit, claimed point indices)`` or None.

    A seed-sized patch bends to fit one far point, so a single far touch is never joined
    to it (:func:`trial_region` needs ``trial_support`` points); but two or more far
    touches at different places that the patch's surface predicts within
    ``gate·√(σ² + s²)`` (``s <= group_std·σ``) and that one refit explains with every
    member within the gate are the same wall (a bore touched again farther along).
    Regions of at least ``group_support`` points are tried, the most points claimed wins.
    """
    s = rs.settings
    pool = rs.unexplained()
    if pool.size < 2:
        return None
    best: tuple[int, int, FitResult, np.ndarray] | None = None
    cand_pts = rs.pts[pool]
    for rid, region in rs.regions.items():
        if len(region.indices) < s.group_support:  # type: ignore[operator]
            continue
        d = np.abs(region.fit.primitive.signed_distance(cand_pts))
        near = d <= s.gate_width * np.hypot(1.0, s.group_std)
        if not near[pool == idx].any() or np.count_nonzero(near) < 2:
            continue
        std = prediction_std(region.fit, cand_pts[near])
        ok = (std <= s.group_std * s.sigma) & (d[near] <= s.gate * np.hypot(s.sigma, std))
        members = pool[near][ok]
        if idx not in members or members.size < 2:
            continue
        res = trial_refit(rs, region, rs.pts[members])
        if res is None:
            continue
        if best is None or members.size > best[0]:
            best = (int(members.size), rid, res, members)
    return None if best is None else (best[1], best[2], best[3])
