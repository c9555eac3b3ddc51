"""The consolidation passes written for spheres and cylinders (tangency, duplicates, chance
cylinders).

* :func:`tangent_sides`: a sphere and a cylinder that look tangent
  (:func:`tangent_pairs`) share the touches near their tangency circle; each goes to the side
  of the circle it lies on, and a sphere end swallowed by a cylinder is split off;
* :func:`rechoose_duplicates`: a cylinder region that duplicates a larger one
  (:func:`duplicates`), or a small one among other primitives, is re-chosen with the simpler
  kinds;
* :func:`drop_unsupported`: a small cylinder whose own touches could not seed a primitive
  is dissolved.

Every pass takes the :class:`~tactile_opt.segmentation.regions.RegionSet` and returns
whether it changed anything.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import fit
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.geometry import Cylinder
from tactile_opt.segmentation.sampling import MAX_DOF, sample_consensus
from tactile_opt.segmentation.seeds import (
    SEED_ALPHA,
    SEED_MAX_RESIDUAL,
    consistent,
    simplest_explaining,
)
from tactile_opt.segmentation.tangency import axial_side, tangent_split

if TYPE_CHECKING:
    from tactile_opt.segmentation.regions import Region, RegionSet

__all__ = [
    "drop_unsupported",
    "duplicates",
    "rechoose_duplicates",
    "tangent_pairs",
    "tangent_sides",
]

_log = logging.getLogger(__name__)


def tangent_pairs(rs: RegionSet) -> list[tuple[Region, Region]]:
    """(cylinder, sphere) region pairs that look tangent: radii within ``tangent_slack``
    of the cylinder's and the sphere centre within ``tangent_slack·R`` of its axis."""
    slack = rs.settings.tangent_slack
    cyls = [r for r in rs.regions.values() if r.fit.kind == "cylinder"]
    sphs = [r for r in rs.regions.values() if r.fit.kind == "sphere"]
    out = []
    for c in cyls:
        cyl = c.fit.primitive
        for s in sphs:
            sph = s.fit.primitive
            q = sph.center - cyl.point
            off = float(np.linalg.norm(q - (q @ cyl.axis) * cyl.axis))
            if abs(sph.radius - cyl.radius) <= slack * cyl.radius and (
                off <= slack * cyl.radius
            ):
                out.append((c, s))
    return out


def tangent_sides(rs: RegionSet) -> bool:
    """Tangent sphere and cylinder: each point goes to the side of the tangency circle it
    lies on (:func:`_assign_sides`), or a sphere is split off the end of a cylinder that
    swallowed it (:func:`_split_sphere_ends`, cylinders with no tangent sphere)."""
    if "sphere" not in rs.settings.kinds:
        return False
    changed, paired = _assign_sides(rs)
    return _split_sphere_ends(rs, paired) or changed


def _assign_sides(rs: RegionSet) -> tuple[bool, set[int]]:
    """Near the tangency circle both surfaces explain a touch within the gate; which one it
    belongs to is decided by its axial side (the cylinder's side is where most of its support
    is): a sphere point on the cylinder's side that the cylinder explains moves to it, and
    conversely. Returns whether points moved and the ids of the paired cylinders."""
    changed = False
    reach = rs.reach
    paired: set[int] = set()
    for c, s in tangent_pairs(rs):
        if c.id not in rs.regions or s.id not in rs.regions:
            continue
        paired.add(c.id)
        cyl = c.fit.primitive
        center = s.fit.primitive.center
        cside = np.sign(np.median(axial_side(rs.pts[c.indices], cyl, center))) or 1.0
        moves = []
        for src, dst, want in ((s, c, 1.0), (c, s, -1.0)):
            idx = np.asarray(src.indices)
            t = cside * axial_side(rs.pts[idx], cyl, center)
            wrong = want * t > 0
            if wrong.any():
                ok, _ = rs.gated(dst, rs.pts[idx[wrong]], reach)
                moves.append((src, dst, idx[wrong][ok]))
        moved = [m for m in moves if m[2].size]
        if not moved:
            continue
        for src, dst, take in moved:
            drop = set(take.tolist())
            src.indices = [i for i in src.indices if i not in drop]
            dst.indices.extend(int(i) for i in take)
            rs.assign[take] = dst.id
        for r in (c, s):
            r.version += 1
        for r in (c, s):
            rs.settle(r)
        changed = True
    return changed, paired


def _split_sphere_ends(rs: RegionSet, paired: set[int]) -> bool:
    """A cylinder of at least ``split_support`` seed sizes with no tangent sphere is tested
    for a tangent-sphere end (:func:`~tactile_opt.segmentation.tangency.tangent_split`) on the
    points no other primitive explains; a split that a free sphere fit confirms (χ² test,
    radius within ``tangent_slack``) becomes a new sphere region."""
    st = rs.settings
    changed = False
    reach = rs.reach
    for rid in sorted(rs.regions):
        c = rs.regions.get(rid)
        if c is None or c.fit.kind != "cylinder" or rid in paired:
            continue
        if len(c.indices) < st.split_support * st.seed_size:
            continue
        key = ("split", rid, c.version, len(c.indices))
        if key in rs.tried:
            continue
        rs.tried.add(key)
        idx = np.asarray(c.indices)
        pts = rs.pts[idx]
        free = ~rs.explained_elsewhere(rid, pts, reach)

        def refit(stay: np.ndarray, c: Region = c, pts: FloatArray = pts) -> Cylinder:
            try:
                return fit(pts[stay], "cylinder", sigma=st.sigma,
                           initial=c.fit).primitive  # type: ignore[return-value]
            except TactileOptError:
                return c.fit.primitive  # type: ignore[return-value]

        pool = rs.unexplained()
        split = tangent_split(pts, c.fit.primitive, st.sigma, refit=refit,
                              extra=rs.pts[pool], candidates=free,
                              min_points=st.seed_size - st.split_short, gate=st.gate)
        if split is None:
            continue
        take = np.concatenate([idx[split.beyond], pool[split.extra]])
        try:
            res = fit(rs.pts[take], "sphere", sigma=st.sigma, initial=split.sphere)
        except TactileOptError:
            continue
        r_cyl = c.fit.primitive.radius
        if not consistent(res, st.sigma, take.size - res.dof) or (
            abs(res.primitive.radius - r_cyl) > st.tangent_slack * r_cyl
        ):
            continue
        drop = set(take.tolist())
        c.indices = [i for i in c.indices if i not in drop]
        c.version += 1
        c.history.append(f"split sphere@{take.size}")
        rs.assign[take] = -1
        sid = rs.new_region(take, res)
        rs.regions[sid].history.append(f"split from {rid}")
        rs.update(rid)
        if sid in rs.regions:
            rs.update(sid)
        changed = True
    return changed


def duplicates(rs: RegionSet) -> list[tuple[Region, Region]]:
    """(smaller, larger) pairs of cylinder regions that are the same cylinder: radii within
    ``tangent_slack``, axes within ``duplicate_angle`` and each axis within
    ``tangent_slack·R`` of the other's points on it."""
    st = rs.settings
    cyls = sorted((r for r in rs.regions.values() if r.fit.kind == "cylinder"),
                  key=lambda r: len(r.indices))
    out = []
    for i, d in enumerate(cyls):
        a = d.fit.primitive
        for c in cyls[i + 1:]:
            b = c.fit.primitive
            q = a.point - b.point
            off = float(np.linalg.norm(q - (q @ b.axis) * b.axis))
            if (
                abs(a.radius - b.radius) <= st.tangent_slack * b.radius
                and abs(float(a.axis @ b.axis)) >= np.cos(st.duplicate_angle)
                and off <= st.tangent_slack * b.radius
            ):
                out.append((d, c))
                break
    return out


def rechoose_duplicates(rs: RegionSet) -> bool:
    """A cylinder region that duplicates a larger one (the same cylinder, see
    :func:`duplicates`) but did not merge with it, or a small one (fewer than
    ``small_region·seed_size`` points) next to other primitives, may be a seed that took a
    touch or two of a neighbouring wall: five parameters bend a cylinder through a sphere
    cap's touches and a body touch. Its points are refitted with the simpler kinds
    by sample consensus (:func:`~tactile_opt.segmentation.sampling.sample_consensus`); a
    kind that explains ``seed_size − consensus_short`` and ``rechoose_share`` of them at the
    seed level replaces the cylinder (Occam's rule), the rest are released."""
    st = rs.settings
    changed = False
    others = [k for k in st.kinds if k != "cylinder" and kind_spec(k).dof <= MAX_DOF]
    small = [r for r in rs.regions.values()
             if r.fit.kind == "cylinder" and len(r.indices) < st.small_region * st.seed_size]
    suspects = {d.id: d for d, _ in duplicates(rs)}
    if len(rs.regions) > 1:
        suspects.update((r.id, r) for r in small)
    for d in sorted(suspects.values(), key=lambda r: r.id):
        if d.id not in rs.regions or not others:
            continue
        key = ("rechoose", d.id, d.version, len(d.indices))
        if key in rs.tried:
            continue
        rs.tried.add(key)
        idx = np.asarray(d.indices)
        least = max(st.seed_size - st.consensus_short,
                    int(np.ceil(st.rechoose_share * idx.size)))
        # sample consensus on the region's own points: a fit of all of them is pulled by
        # the neighbouring wall's touch, so dropping the worst point drops a good one
        cons = sample_consensus(rs.pts[idx], others, st.sigma, rs.rng,
                                gate=st.gate, min_inliers=least)
        if cons is None:
            continue
        chosen = simplest_explaining(
            rs.pts[idx[cons.inliers]], [cons.kind], st.sigma, max_release=0.0,
            alpha=SEED_ALPHA, max_residual=SEED_MAX_RESIDUAL,
            initial={cons.kind: cons.primitive},  # type: ignore[dict-item]
        )
        if chosen is None or chosen[1].size < least:
            continue
        result, kept = chosen
        kept = cons.inliers[kept]
        d.history.append(f"cylinder->{result.kind}@{kept.size} (duplicate)")
        rs.assign[np.setdiff1d(idx, idx[kept])] = -1
        d.fit, d.indices = result, [int(i) for i in idx[kept]]
        d.selected_at = kept.size
        d.version += 1
        rs.update(d.id)
        changed = True
    return changed


def drop_unsupported(rs: RegionSet) -> bool:
    """Dissolve a small cylinder whose own touches could not seed a primitive.

    A cylinder region of fewer than ``small_cylinder`` points has at most 6 residual
    degrees of freedom: five parameters bend it through a few touches of each of two or
    three walls and the χ² test passes. Its *own* points are those farther than the widest
    gate of ``add`` (``gate·σ·√(1 + prediction_cap²)``) from every other primitive's surface
    (no proximity test: the question is whether other surfaces explain them); when fewer
    than ``seed_size − consensus_short`` of them remain (the least a consensus seed starts
    from), the region rests on touches that other primitives explain, and it is dissolved:
    the other primitives take back their touches, the rest wait unexplained (a wall of
    fewer touches than a seed is not required). A seed of exactly the dropped points is
    not formed again.
    """
    st = rs.settings
    if len(rs.regions) < 2:
        return False
    changed = False
    lim = st.widest_gate
    need = st.seed_size - st.consensus_short
    for rid in sorted(rs.regions, key=lambda r: len(rs.regions[r].indices)):
        region = rs.regions.get(rid)
        if region is None or region.fit.kind != "cylinder" or len(rs.regions) < 2:
            continue
        if len(region.indices) >= st.small_cylinder:
            continue
        pts = rs.pts[region.indices]
        shared = np.zeros(len(region.indices), dtype=bool)
        for q in rs.regions.values():
            if q.id != rid:
                shared |= np.abs(q.fit.primitive.signed_distance(pts)) <= lim
        if np.count_nonzero(~shared) >= need:
            continue
        _log.debug("dropping cylinder %d (%d points, %d own)", rid, len(region.indices),
                   int(np.count_nonzero(~shared)))
        rs.dropped.add(tuple(sorted(region.indices)))
        rs.dissolve(region)
        for q in list(rs.regions.values()):
            if q.id in rs.regions and rs.absorb(q):
                rs.update(q.id)
        changed = True
    return changed
