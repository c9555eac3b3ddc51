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

The block is grown, then trimmed (:func:`_block`, :func:`_without_passengers`). The refitted
taker's gate is applied to the rest again, up to twice, since its surface is now known
further: a bore's touches just beyond where its extrapolation was trusted go with the others
instead of spoiling the rest's fit. After the move is accepted, the moved points nearer the
giver's new fit than the taker's go back, when the pair's χ² is lower still: where the
taker's surface, extended, crosses the giver's wall, the giver's own touches are in both
gates. (Found by random examples of the unit case of ``tests/segmentation/test_cession.py``;
the seeds are its ``@example`` entries.)
"""

from __future__ import annotations

from statistics import NormalDist

import numpy as np

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, fit
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.segmentation.regions import Region, RegionSet

__all__ = ["MIN_GAIN", "cede", "cede_all"]

#: A block move: the moved and the kept point indices, (k,) and (m,), and the taker's refit.
Block = tuple[np.ndarray, np.ndarray, FitResult]
#: An accepted move: a :data:`Block` and the giver's fit with the kept points.
Move = tuple[np.ndarray, np.ndarray, FitResult, FitResult]

#: Least fall of the pair's χ² (in σ²) for a cession to be kept: the 95 % point of χ² with one
#: degree of freedom (3.84), the conventional level of a likelihood-ratio test. Checked (not
#: chosen) on two development runs: of the cessions a zero threshold kept, it keeps 3 of 4 on
#: the arm's 2 % junction run (gains 1.8, 6.3, 8.0, 12.2) and 1 of 7 in a 45° elbow whose bend
#: they starved (gains 0.4–3.7, and 12.5). (χ²₁'s quantile is the square of the normal's:
#: no scipy.stats, which would load scipy.spatial with the exploration package.)
MIN_GAIN = NormalDist().inv_cdf(0.975) ** 2


def cede(rs: RegionSet, giver: Region, taker: Region) -> bool:
    """Move the block of ``giver``'s points that ``taker``'s gate explains (grown by the
    refitted taker's gate, trimmed of the giver's own touches) to ``taker`` if the pair then
    fits better (see the module docstring); whether it did."""
    key = ("cede", giver.id, giver.version, taker.id, taker.version)
    if key in rs.tried:
        return False
    rs.tried.add(key)
    sigma = rs.settings.sigma
    before = taker.fit.cost + giver.fit.cost

    def gains(cost: float) -> bool:  # the pair's χ² falls by more than MIN_GAIN
        return (before - cost) / sigma**2 > MIN_GAIN

    try:
        block = _block(rs, giver, taker)
        if block is None:
            return False
        moved, rest, took = block
        # the rest's fit (automatic starts, the costly one) only when it could still gain
        if not (took.converged and gains(took.cost)):
            return False
        kept = fit(rs.pts[rest], giver.fit.kind, sigma=sigma)
    except TactileOptError:
        return False
    if not (kept.converged and gains(took.cost + kept.cost)):
        return False
    moved, rest, took, kept = _without_passengers(rs, giver, taker, (moved, rest, took, kept))
    rs.assign[moved] = taker.id
    taker.indices.extend(int(i) for i in moved)
    giver.indices = [int(i) for i in rest]
    for region, result in ((taker, took), (giver, kept)):
        region.fit = result
        region.version += 1
    giver.history.append(f"ceded {moved.size} to {taker.id}")
    return True


def _block(rs: RegionSet, giver: Region, taker: Region) -> Block | None:
    """The block of ``giver``'s points to move to ``taker``, and the taker's warm refit.

    Returns
    -------
    (moved, rest, took) or None
        ``moved`` (k,) and ``rest`` (m,) point indices, ``took`` the taker's fit with
        ``moved``; ``None`` when the taker's gate explains none of the giver's points, or no
        seed's worth would be kept (hand-over's case).

    The refitted taker's gate is applied to the rest again, twice at most; a regate that
    would leave less than a seed, a refit that does not converge or raises, ends the growth
    with the block before it.
    """
    idx = np.asarray(giver.indices)
    ok, _ = rs.gated(taker, rs.pts[idx], rs.reach)
    moved, rest = idx[ok], idx[~ok]
    if moved.size == 0 or rest.size < rs.settings.seed_size:
        return None
    took = _refit(rs, taker, moved, taker.fit)
    for _ in range(2):
        grown = Region(taker.id, took, [*taker.indices, *(int(i) for i in moved)], 0)
        ok, _ = rs.gated(grown, rs.pts[rest], rs.reach)
        if not np.any(ok) or rest.size - int(ok.sum()) < rs.settings.seed_size:
            break
        try:
            more = _refit(rs, taker, np.r_[moved, rest[ok]], took)
        except TactileOptError:
            break
        if not more.converged:
            break
        moved, rest, took = np.r_[moved, rest[ok]], rest[~ok], more
    return moved, rest, took


def _refit(rs: RegionSet, taker: Region, moved: np.ndarray, start: FitResult) -> FitResult:
    """``taker``'s fit with its points and ``moved``, warm from ``start``."""
    pts = rs.pts[np.r_[taker.indices, moved]]
    return fit(pts, taker.fit.kind, sigma=rs.settings.sigma, initial=start)


def _without_passengers(rs: RegionSet, giver: Region, taker: Region, move: Move) -> Move:
    """The accepted ``move`` ``(moved, rest, took, kept)`` without its passengers, if that fits
    better: the moved points nearer the giver's new fit (``kept``) than the taker's (``took``).

    The block is every point the taker's gate explains, so touches of the giver's own wall
    where the taker's surface, extended, crosses it go with the touches it came for and pull
    the taker's fit towards them. Their return costs one more warm fit of each region, kept
    when both converge and the pair's cost is lower still (so the gain over the regions before
    the move stays above :data:`MIN_GAIN`).
    """
    moved, rest, took, kept = move
    pts = rs.pts[moved]
    back = np.abs(kept.primitive.signed_distance(pts)) < np.abs(took.primitive.signed_distance(pts))
    if not np.any(back) or np.all(back):
        return move
    sigma = rs.settings.sigma
    moved2, rest2 = moved[~back], np.r_[rest, moved[back]]
    try:
        took2 = _refit(rs, taker, moved2, took)
        kept2 = fit(rs.pts[rest2], giver.fit.kind, sigma=sigma, initial=kept)
    except TactileOptError:
        return move
    if took2.converged and kept2.converged and took2.cost + kept2.cost < took.cost + kept.cost:
        return moved2, rest2, took2, kept2
    return move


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
