"""Consolidation of the map: an explicit, ordered list of passes run to a fixed point.

:data:`PASSES` is run in order, every pass every round, for at most
``consolidation_rounds`` rounds or until a round changes nothing:

1. ``reassign``: every supporting point goes to the primitive that explains it best;
2. ``tangent sides``: tangent sphere and cylinder share their touches by side, sphere ends
   are split off cylinders (:func:`~tactile_opt.segmentation.sphere_cylinder.tangent_sides`);
3. ``merge``: every pair one surface explains is merged
   (:func:`~tactile_opt.segmentation.merging.merge_all`);
4. ``replace by larger``: two adjacent regions one larger model explains at the noise level
   are replaced by it (a cylinder chain by a torus, spheres by a cone, cylinders on an oval
   bore by an elliptic cylinder; :func:`~tactile_opt.segmentation.replacement.replace_by_larger`);
5. ``hand over``: a region the other primitives explain is dissolved into them;
6. ``cede``: a region gives another the points that one explains, when the pair then fits
   better (:func:`~tactile_opt.segmentation.cession.cede_all`);
7. ``simplify``: Occam's rule on each region's own points;
8. ``re-choose duplicates``: duplicate and small cylinders are re-chosen with simpler kinds
   (:func:`~tactile_opt.segmentation.sphere_cylinder.rechoose_duplicates`);
9. ``re-seed``: seeds around the points this round released (all unexplained points in
   batch mode);
10. ``consensus seeds``: sample-consensus seeds among the unexplained points
   (:mod:`~tactile_opt.segmentation.sampling`);
11. ``elbow seeds``: the bend tangent to two cylinders of one radius whose axes meet, when
   it explains more touches (:func:`~tactile_opt.segmentation.elbow_seeds.elbow_seeds`);
12. ``drop unsupported``: small cylinders resting on other walls' touches are dissolved
   (:func:`~tactile_opt.segmentation.sphere_cylinder.drop_unsupported`).

:func:`grow_all` is the batch fit and grow of every stored point (seeds in order of
compactness, then a full consolidation); :func:`~tactile_opt.segmentation.segment` and the
map's re-segmentation use it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, fit
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.segmentation.cession import cede_all
from tactile_opt.segmentation.elbow_seeds import elbow_seeds
from tactile_opt.segmentation.merging import merge_all
from tactile_opt.segmentation.regions import RegionSet
from tactile_opt.segmentation.replacement import replace_by_larger
from tactile_opt.segmentation.sampling import MAX_DOF, sample_consensus
from tactile_opt.segmentation.seeds import (
    SEED_ALPHA,
    SEED_MAX_RESIDUAL,
    consistent,
    simplest_explaining,
)
from tactile_opt.segmentation.sphere_cylinder import (
    drop_unsupported,
    rechoose_duplicates,
    tangent_pairs,
    tangent_sides,
)

__all__ = [
    "PASSES",
    "ConsolidationPass",
    "Round",
    "consensus_seeds",
    "consolidate",
    "established",
    "grow_all",
    "hand_over",
    "reassign",
    "reseed",
    "simplify",
]


@dataclass(frozen=True)
class Round:
    """What a pass may need to know about the current round.

    Attributes
    ----------
    full : bool
        Batch mode: re-seed around every unexplained point, always search consensus seeds.
    before : frozenset of int
        The unexplained points when the round started.
    """

    full: bool
    before: frozenset[int]


@dataclass(frozen=True)
class ConsolidationPass:
    """One pass: ``run(region_set, round)`` returns whether it changed the map."""

    name: str
    run: Callable[[RegionSet, Round], bool]


def consolidate(rs: RegionSet, full: bool = False) -> bool:
    """Run :data:`PASSES` in order until a round changes nothing (at most
    ``consolidation_rounds`` rounds); whether anything changed.

    ``full`` re-seeds around every unexplained point (the batch
    :func:`~tactile_opt.segmentation.segment`); otherwise only around the points the round
    released (the incremental map: ``add`` already tried a seed around its own point).
    """
    changed_any = False
    for _ in range(rs.settings.consolidation_rounds):
        rnd = Round(full, frozenset(rs.unexplained().tolist()))
        changed = False
        for p in PASSES:
            changed = p.run(rs, rnd) or changed
        changed_any = changed_any or changed
        if not changed:
            break
    return changed_any


def grow_all(rs: RegionSet) -> None:
    """Batch fit and grow of the stored points: seeds in order of compactness (the radius of
    each point's ``seed_size``-nearest neighbourhood, smallest first) among the points not
    yet assigned, then a full consolidation."""
    k = rs.settings.seed_size
    if rs.n < k:
        return
    stored = rs.points
    dist = np.linalg.norm(stored[:, None, :] - stored[None, :, :], axis=2)
    radius = np.sort(dist, axis=1)[:, k - 1]
    for i in np.argsort(radius, kind="stable"):
        if rs.assign[i] < 0:
            rs.seed_around(int(i))
    consolidate(rs, full=True)


def reassign(rs: RegionSet) -> bool:
    """Give every supporting point to the primitive that explains it best.

    A point moves when another primitive explains it (the gate of ``add``) with a
    normalised distance ``|d|/√(σ² + s²)`` smaller by ``reassign_margin`` than its own
    primitive's. A region that lost points is refitted with a fresh model choice (a seed
    that took a point of the neighbouring wall may have needed a wrong kind to fit it).
    Points near a tangency are left to :func:`tangent_sides`.
    """
    if len(rs.regions) < 2:
        return False
    idx = np.flatnonzero(rs.assign[: rs.n] >= 0)
    pts = rs.pts[idx]
    reach = rs.reach
    ids = sorted(rs.regions)
    z = np.full((len(ids), idx.size), np.inf)
    for j, rid in enumerate(ids):
        region = rs.regions[rid]
        ok, _ = rs.gated(region, pts, reach)
        look = ok | (rs.assign[idx] == rid)
        if look.any():
            z[j, look] = rs.normalised_distance(region, pts[look])
    pos = {rid: j for j, rid in enumerate(ids)}
    cur = np.array([pos[int(r)] for r in rs.assign[idx]])
    best = np.argmin(z, axis=0)
    cols = np.arange(idx.size)
    move = (best != cur) & (z[best, cols] + rs.settings.reassign_margin < z[cur, cols])
    for c, sph in tangent_pairs(rs):  # the side of the tangency decides (see there)
        pair = {pos[c.id], pos[sph.id]}
        move &= ~(np.isin(cur, list(pair)) & np.isin(best, list(pair)))
    if not move.any():
        return False
    losers = {ids[j] for j in cur[move]}
    for k in np.flatnonzero(move):
        i, src, dst = int(idx[k]), ids[cur[k]], ids[best[k]]
        rs.regions[src].indices.remove(i)
        rs.regions[dst].indices.append(i)
        rs.assign[i] = dst
    for rid in {ids[j] for j in best[move]} | losers:
        region = rs.regions.get(rid)
        if region is None:
            continue
        if rid in losers:
            region.selected_at = 0  # a fresh model choice
        if rs.too_small(region):
            rs.dissolve(region)
            continue
        region.version += 1
        rs.update(rid)
    return True


def hand_over(rs: RegionSet) -> bool:
    """Dissolve a region whose points the other primitives explain.

    Regions are visited smallest first. A region is dissolved when at least as many of its
    points are explained by other primitives (the gate of ``add``) as are not, the rest
    cannot form a seed, and every receiving primitive stays consistent with the noise
    (χ² test) once refitted with the points it receives. This removes a seed that mixed
    two walls: each wall's primitive takes back its own points.
    """
    changed = False
    reach = rs.reach
    tangent = {s.id for _, s in tangent_pairs(rs)}
    for rid in sorted(rs.regions, key=lambda r: len(rs.regions[r].indices)):
        region = rs.regions.get(rid)
        if region is None or len(rs.regions) < 2 or rid in tangent:
            continue
        idx = np.asarray(region.indices)
        pts = rs.pts[idx]
        others = [q for q in rs.regions.values() if q.id != rid]
        z = np.full((len(others), idx.size), np.inf)
        for j, q in enumerate(others):
            ok, _ = rs.gated(q, pts, reach)
            dq = np.abs(q.fit.primitive.signed_distance(pts))
            z[j, ok] = dq[ok]
        best = np.argmin(z, axis=0)
        explained = np.isfinite(z[best, np.arange(idx.size)])
        rest = int(np.count_nonzero(~explained))
        if rest >= rs.settings.seed_size or explained.sum() < rest:
            continue
        refits = _receiving_refits(rs, others, idx[explained], best[explained])
        if refits is None:
            continue
        rs.dissolve(region)
        for qid, (res, union) in refits.items():
            q = rs.regions[qid]
            q.fit, q.indices = res, union
            q.version += 1
            q.history.append(f"took {rid}")
            rs.assign[np.asarray(union)] = qid
        for qid in refits:
            if qid in rs.regions:
                rs.update(qid)
        changed = True
    return changed


def _receiving_refits(
    rs: RegionSet, others: list, take: np.ndarray, receiver: np.ndarray
) -> dict[int, tuple[FitResult, list[int]]] | None:
    """Each receiving region refitted with the points ``take`` it receives (``receiver``:
    positions in ``others``), or None if a refit fails or is not consistent."""
    refits: dict[int, tuple[FitResult, list[int]]] = {}
    for j, q in enumerate(others):
        mine = take[receiver == j]
        if mine.size == 0:
            continue
        union = np.concatenate([np.asarray(q.indices), mine])
        try:
            res = fit(rs.pts[union], q.fit.kind, sigma=rs.settings.sigma, initial=q.fit)
        except TactileOptError:
            return None
        if not consistent(res, rs.settings.sigma, union.size - res.dof):
            return None
        refits[q.id] = (res, [int(i) for i in union])
    return refits


def simplify(rs: RegionSet) -> bool:
    """Occam's rule on each region's own points.

    The points of a region that another primitive also explains are *shared*; if a kind
    with fewer parameters explains the rest (at the strict seed level), the region becomes
    that kind on the rest and the shared points go to the other primitives. A seed that
    took one touch of the neighbouring wall needs a bent surface (a tilted cylinder through
    a sphere cap) to fit it; without that touch the simpler true kind fits.
    """
    st = rs.settings
    changed = False
    reach = rs.reach
    tangent = {s.id for _, s in tangent_pairs(rs)}
    for rid in sorted(rs.regions):
        region = rs.regions.get(rid)
        if region is None or len(rs.regions) < 2 or rid in tangent:
            continue
        dof = kind_spec(region.fit.kind).dof
        simpler = [k for k in st.kinds if kind_spec(k).dof < dof]
        if not simpler:
            continue
        idx = np.asarray(region.indices)
        shared = rs.explained_elsewhere(rid, rs.pts[idx], reach)
        if not shared.any() or shared.all():
            continue
        own = idx[~shared]
        key = ("simplify", tuple(own.tolist()))
        if key in rs.tried:
            continue
        chosen = simplest_explaining(
            rs.pts[own], simpler, st.sigma, max_release=0.0, alpha=SEED_ALPHA
        )
        if chosen is None:
            rs.tried.add(key)
            continue
        result, _ = chosen
        region.history.append(f"{region.fit.kind}->{result.kind}@{own.size} (simplified)")
        region.fit, region.indices = result, [int(i) for i in own]
        region.selected_at = own.size
        region.version += 1
        rs.assign[idx[shared]] = -1
        rs.update(rid)
        for q in list(rs.regions.values()):
            if q.id != rid and q.id in rs.regions:
                if rs.absorb(q):
                    rs.update(q.id)
        changed = True
    return changed


def reseed(rs: RegionSet, around: set[int] | None = None) -> bool:
    """Try a seed around every unexplained point (or only those in ``around``), the most
    compact neighbourhoods first (a group already rejected is not fitted again)."""
    pool = rs.unexplained()
    if pool.size < rs.settings.seed_size or (around is not None and not around):
        return False
    pts = rs.pts[pool]
    dist = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    radius = np.sort(dist, axis=1)[:, rs.settings.seed_size - 1]
    created = False
    for i in pool[np.argsort(radius, kind="stable")]:
        if around is not None and int(i) not in around:
            continue
        if rs.assign[i] < 0 and rs.seed_around(int(i)) is not None:
            created = True
    return created


def consensus_seeds(rs: RegionSet, full: bool) -> bool:
    """Seeds by sample consensus among the unexplained points
    (:func:`~tactile_opt.segmentation.sampling.sample_consensus`): the hypothesis that
    explains the most of them, if it explains at least ``seed_size`` and one kind explains
    its consensus set at the strict seed level, becomes a new primitive; repeated until
    none is found. This finds a sparse wall whose touches are never each other's nearest
    neighbours. The incremental map searches again only once the unexplained points have
    grown by ``consensus_growth`` (``full``: always)."""
    created = False
    kinds = [k for k in rs.settings.kinds if kind_spec(k).dof <= MAX_DOF]
    while True:
        found = _consensus_candidate(rs, kinds, full)
        if found is None:
            break
        _seed_from_consensus(rs, *found)
        created = True
        rs.consensus_at = 0
    return created


def _consensus_candidate(
    rs: RegionSet, kinds: list[str], full: bool
) -> tuple[np.ndarray, FitResult] | None:
    """The points and fit of the next consensus seed, or None (stop searching)."""
    st = rs.settings
    need = st.seed_size - st.consensus_short
    pool = rs.unexplained()
    if pool.size < need:
        return None
    if not full and pool.size < st.consensus_growth * rs.consensus_at:
        return None
    least = st.seed_size
    if not full and not established(rs):
        least = max(least, int(np.ceil(st.consensus_majority * pool.size)))
    key = ("consensus", tuple(pool.tolist()))
    if key in rs.tried:
        return None
    rs.tried.add(key)
    rs.consensus_at = pool.size
    cand = rs.assign[: rs.n] < 0
    cons = sample_consensus(rs.points, kinds, st.sigma, rs.rng,
                            gate=st.gate, min_inliers=least,
                            candidates=cand, min_candidates=need,
                            max_others=st.consensus_others)
    if cons is None:
        return None
    take = cons.inliers
    chosen = simplest_explaining(
        rs.pts[take], kinds, st.sigma, max_release=st.consensus_release, alpha=SEED_ALPHA,
        max_residual=SEED_MAX_RESIDUAL,
        initial={cons.kind: cons.primitive},  # type: ignore[dict-item]
    )
    if chosen is None or chosen[1].size < st.seed_size - 1:
        return None
    result, kept = chosen
    take = take[kept]
    if tuple(sorted(int(i) for i in take)) in rs.dropped:
        return None
    return take, result


def _seed_from_consensus(rs: RegionSet, take: np.ndarray, result: FitResult) -> None:
    """A new region of the consensus set ``take``: the donors (regions that held some of its
    points) lose them, the ones too small to stand are dissolved, the rest updated."""
    donors = {int(r) for r in rs.assign[take] if r >= 0}
    drop = set(take.tolist())
    for rid in donors:
        region = rs.regions[rid]
        region.indices = [i for i in region.indices if i not in drop]
        region.version += 1
    rs.assign[take] = -1
    nid = rs.new_region(take, result)
    rs.regions[nid].history.append(f"consensus@{take.size}")
    for rid in sorted(donors):  # first dissolve the donors too small to stand
        region = rs.regions[rid]
        if rs.too_small(region):
            rs.dissolve(region)
    for rid in sorted(donors):
        if rid in rs.regions:
            rs.update(rid)
    if nid in rs.regions:
        rs.update(nid)


def established(rs: RegionSet) -> bool:
    """Whether some primitive holds at least ``small_region·seed_size`` points.

    Until then the incremental map accepts a consensus seed only when it explains at least
    ``consensus_majority`` of the unexplained touches (the largest wall of a sparse set).
    While no wall is established every touch is unexplained, and among 20 touches spread
    over three walls that meet (a bore, its cap, its top plate) a 5-parameter cylinder
    explains 8 touches of all three by chance; such a seed takes the body touches that
    follow and the map fragments.
    """
    least = rs.settings.small_region * rs.settings.seed_size
    return any(len(r.indices) >= least for r in rs.regions.values())


def _plain(run: Callable[[RegionSet], bool]) -> Callable[[RegionSet, Round], bool]:
    return lambda rs, rnd: run(rs)


def _reseed_pass(rs: RegionSet, rnd: Round) -> bool:
    around = None if rnd.full else set(rs.unexplained().tolist()) - rnd.before
    return reseed(rs, around)


#: The consolidation passes, in the order :func:`consolidate` runs them.
PASSES: tuple[ConsolidationPass, ...] = (
    ConsolidationPass("reassign", _plain(reassign)),
    ConsolidationPass("tangent sides", _plain(tangent_sides)),
    ConsolidationPass("merge", _plain(merge_all)),
    ConsolidationPass("replace by larger", _plain(replace_by_larger)),
    ConsolidationPass("hand over", _plain(hand_over)),
    ConsolidationPass("cede", _plain(cede_all)),
    ConsolidationPass("simplify", _plain(simplify)),
    ConsolidationPass("re-choose duplicates", _plain(rechoose_duplicates)),
    ConsolidationPass("re-seed", _reseed_pass),
    ConsolidationPass("consensus seeds", lambda rs, rnd: consensus_seeds(rs, rnd.full)),
    ConsolidationPass("elbow seeds", _plain(elbow_seeds)),
    ConsolidationPass("drop unsupported", _plain(drop_unsupported)),
)
