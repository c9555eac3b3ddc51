"""Cession: a region gives another the points that region explains, when the pair then fits
better (numpy + the fits).

:func:`~tactile_opt.segmentation.consolidation.reassign` moves one point at a time, to the
primitive that explains it *better*; a region that grew over two walls explains its own points
well, because its fit bent to hold them. Two bores that diverge at a few degrees are, deep in
the junction, the main bore's wall on one side and the lateral bore's on the other: one tilted
cylinder between the two explains both sides within the gates of rough walls (measured on the
arm, 2 % irregularity: 31 lateral and 20 main-bore touches held by one cylinder 32 % off the
lateral bore, while the main bore's own cylinder explained those 20 within its gate).

:func:`cede_all` tries, for every ordered pair (giver, taker), the block move of the giver's
points that the taker's gate explains: the taker is refitted with them (warm) and the giver
with the rest (automatic starts: the rest may lie in another basin than the mixed fit), both
of their own kinds. The move is kept when both fits converge (the χ² test included) and the
pair's χ² falls by more than :data:`MIN_GAIN`: the number of parameters is unchanged, so a
lower cost is a higher likelihood, but touches near where two surfaces meet or touch (an
elbow's bend and its legs) fit either, and moving them gains a little by chance every time.
A pair already tried is not tried again until one of the two regions changes.

The block is grown and trimmed once each way (:func:`_block`, :func:`_without_passengers`):
the refitted taker's gate is applied to the rest again, since its surface is now known
further; and the moved points the giver's new fit explains better go back, when the pair's
χ² is lower still, since where the taker's surface, extended, crosses the giver's wall the
giver's own touches are in both gates. (Measured on the unit case of
``tests/segmentation/test_cession.py``: without them its property failed on seeds 43 and 48,
a lateral touch outside the main bore's gate kept by it; 100 and 112, the lateral radius
3.2σ off; 213, nothing ceded; of 0–199 and 213. With them it holds on 0–299 and 2001.)
"""

from __future__ import annotations

from statistics import NormalDist

import numpy as np

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, fit
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.segmentation.regions import Region, RegionSet

__all__ = ["MIN_GAIN", "cede", "cede_all"]

#: Least fall of the pair's χ² (in σ²) for a cession to be kept: the 95 % point of χ² with one
#: degree of freedom (3.84), the conventional level of a likelihood-ratio test. Checked (not
#: chosen) on two development runs: of the cessions a zero threshold kept, it keeps 3 of 4 on
#: the arm's 2 % junction run (gains 1.8, 6.3, 8.0, 12.2) and 1 of 7 in a 45° elbow whose bend
#: they starved (gains 0.4–3.7, and 12.5). (χ²₁'s quantile is the square of the normal's:
#: no scipy.stats, which would load scipy.spatial with the exploration package.)
MIN_GAIN = NormalDist().inv_cdf(0.975) ** 2


def cede(rs: RegionSet, giver: Region, taker: Region) -> bool:
    """Move the points of ``giver`` that ``taker``'s gate explains to ``taker`` if the pair
    then fits better (see the module docstring); whether it did."""
    key = ("cede", giver.id, giver.version, taker.id, taker.version)
    if key in rs.tried:
        return False
    rs.tried.add(key)
    sigma = rs.settings.sigma
    before = taker.fit.cost + giver.fit.cost
    try:
        block = _block(rs, giver, taker)
        if block is None:
            return False
        moved, rest, took = block
        # the rest's fit (automatic starts, the costly one) only when it could still gain
        if not (took.converged and (before - took.cost) / sigma**2 > MIN_GAIN):
            return False
        kept = fit(rs.pts[rest], giver.fit.kind, sigma=sigma)
    except TactileOptError:
        return False
    if not kept.converged or not (before - took.cost - kept.cost) / sigma**2 > MIN_GAIN:
        return False
    moved, rest, took, kept = _without_passengers(rs, giver, taker, moved, rest, took, kept)
    rs.assign[moved] = taker.id
    taker.indices.extend(int(i) for i in moved)
    giver.indices = [int(i) for i in rest]
    for region, result in ((taker, took), (giver, kept)):
        region.fit = result
        region.version += 1
    giver.history.append(f"ceded {moved.size} to {taker.id}")
    return True


def _block(rs: RegionSet, giver: Region, taker: Region) -> tuple | None:
    """The giver's points the taker's gate explains, the rest, and the taker's warm refit
    with them; ``None`` when there is nothing to give or no seed's worth would be kept
    (hand-over's case).

    The refitted taker's surface is known further, so its gate is applied again to the rest
    (twice at most): a bore's touches just beyond where its extrapolation was trusted go
    with the others, instead of spoiling the rest's fit.
    """
    idx = np.asarray(giver.indices)
    ok, _ = rs.gated(taker, rs.pts[idx], rs.reach)
    moved, rest = idx[ok], idx[~ok]
    took = taker.fit
    for regate in (True, True, False):
        if moved.size == 0 or rest.size < rs.settings.seed_size:
            return None
        took = fit(rs.pts[np.r_[taker.indices, moved]], taker.fit.kind,
                   sigma=rs.settings.sigma, initial=took)  # fmt: skip
        if not regate:
            break
        grown = Region(taker.id, took, [*taker.indices, *(int(i) for i in moved)], 0)
        ok, _ = rs.gated(grown, rs.pts[rest], rs.reach)
        if not np.any(ok):
            break
        moved, rest = np.r_[moved, rest[ok]], rest[~ok]
    return moved, rest, took


def _without_passengers(rs: RegionSet, giver: Region, taker: Region, moved: np.ndarray,
                        rest: np.ndarray, took: FitResult, kept: FitResult) -> tuple:
    """The block move ``(moved, rest, took, kept)`` without its passengers, if that fits
    better: the moved points that the giver's new fit explains better than the taker's.

    The block is every point the taker's gate explains, so touches of the giver's own wall
    where the taker's surface, extended, crosses it go with the touches it came for and pull
    the taker's fit towards them. Their return is one more warm fit of each region, kept when
    the pair's χ² is lower still.
    """
    pts = rs.pts[moved]
    back = np.abs(kept.primitive.signed_distance(pts)) < np.abs(took.primitive.signed_distance(pts))
    if not np.any(back) or np.all(back):
        return moved, rest, took, kept
    sigma = rs.settings.sigma
    moved2, rest2 = moved[~back], np.r_[rest, moved[back]]
    try:
        took2 = fit(rs.pts[np.r_[taker.indices, moved2]], taker.fit.kind, sigma=sigma,
                    initial=took)  # fmt: skip
        kept2 = fit(rs.pts[rest2], giver.fit.kind, sigma=sigma, initial=kept)
    except TactileOptError:
        return moved, rest, took, kept
    if took2.converged and kept2.converged and took2.cost + kept2.cost < took.cost + kept.cost:
        return moved2, rest2, took2, kept2
    return moved, rest, took, kept


def cede_all(rs: RegionSet) -> bool:
    """:func:`cede` over every ordered pair of regions, largest givers first; whether any
    point moved. A giver that ceded is updated (refit, release, absorb), then its taker."""
    changed = False
    order = sorted(rs.regions, key=lambda r: (-len(rs.regions[r].indices), r))
    for gid in order:
        for tid in order:
            giver, taker = rs.regions.get(gid), rs.regions.get(tid)
            if giver is None or taker is None or gid == tid:
                continue
            if len(giver.indices) <= kind_spec(giver.fit.kind).dof:
                continue
            if cede(rs, giver, taker):
                changed = True
                rs.settle(giver)
                if tid in rs.regions:
                    rs.update(tid)
    return changed
