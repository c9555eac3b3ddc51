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
"""

from __future__ import annotations

from statistics import NormalDist

import numpy as np

from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import fit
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
    idx = np.asarray(giver.indices)
    ok, _ = rs.gated(taker, rs.pts[idx], rs.reach)
    moved, rest = idx[ok], idx[~ok]
    if moved.size == 0 or rest.size < rs.settings.seed_size:
        return False  # nothing to give, or no seed's worth kept: hand-over's case
    sigma = rs.settings.sigma
    before = taker.fit.cost + giver.fit.cost
    try:
        took = fit(rs.pts[np.r_[taker.indices, moved]], taker.fit.kind, sigma=sigma,
                   initial=taker.fit)  # fmt: skip
        # the rest's fit (automatic starts, the costly one) only when it could still gain
        if not (took.converged and (before - took.cost) / sigma**2 > MIN_GAIN):
            return False
        kept = fit(rs.pts[rest], giver.fit.kind, sigma=sigma)
    except TactileOptError:
        return False
    if not kept.converged or not (before - took.cost - kept.cost) / sigma**2 > MIN_GAIN:
        return False
    rs.assign[moved] = taker.id
    taker.indices.extend(int(i) for i in moved)
    giver.indices = [int(i) for i in rest]
    for region, result in ((taker, took), (giver, kept)):
        region.fit = result
        region.version += 1
    giver.history.append(f"ceded {moved.size} to {taker.id}")
    return True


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
