"""Re-segmentation: the incremental map checked against a batch segmentation of its points.

The incremental map seeds on the touches it has. While they are few, a seed's nearest
neighbours span the walls that meet (a bore, its cap, its top plate) and five cylinder
parameters bend through 8 touches of two or three walls within the noise (3 residual degrees
of freedom: the χ² test has no power). Such a chance region stays consistent as it grows, so
no consolidation pass undoes it, and the true walls' touches end up divided among several.
The batch (:func:`~tactile_opt.segmentation.consolidation.grow_all`) seeds on all the touches
at once, the most compact neighbourhoods first (single walls once touches are dense).

:func:`resegment` runs the batch when the map's points reach ``small_region·seed_size`` and
every time they have grown by ``resegment_growth`` since; the batch replaces the map when it
has fewer primitives and a description length (:func:`description_length`) lower by
``resegment_evidence``. A replaced region keeps the id of the old region it shares the most
points with.
"""

from __future__ import annotations

import dataclasses
import logging

import numpy as np

from tactile_opt.segmentation.consolidation import grow_all
from tactile_opt.segmentation.regions import Region, RegionSet

__all__ = ["adopt", "description_length", "due", "resegment"]

_log = logging.getLogger(__name__)


def description_length(rs: RegionSet) -> float:
    """BIC of a segmentation in χ² units: ``Σ_regions (Σ d²/σ² + dof·ln N)`` plus ``gate²``
    per unexplained point (the cost of a point released by a merge), ``N`` the points."""
    st = rs.settings
    n = max(rs.n, 2)
    total = st.gate**2 * rs.unexplained().size
    for r in rs.regions.values():
        d = r.fit.primitive.signed_distance(rs.pts[r.indices])
        total += float(d @ d) / st.sigma**2 + r.fit.dof * np.log(n)
    return total


def due(rs: RegionSet) -> bool:
    """Whether the map has reached its next re-segmentation size (and move that size on)."""
    if rs.n < rs.resegment_at:
        return False
    rs.resegment_at = int(np.ceil(rs.settings.resegment_growth * rs.n))
    return True


def resegment(rs: RegionSet) -> bool:
    """Replace the regions of ``rs`` by a batch segmentation of its points when that is the
    better and more economical description (module docstring); whether it did.

    The batch draws its consensus samples from its own generator, seeded from the map's
    seed and point count: the map's own draws are not consumed.
    """
    if len(rs.regions) < 2:
        return False
    seed = int(np.random.SeedSequence([rs.settings.seed, rs.n]).generate_state(1)[0])
    other = RegionSet(dataclasses.replace(rs.settings, seed=seed))
    for p in rs.points:
        other.append(p)
    grow_all(other)
    if len(other.regions) >= len(rs.regions):
        return False
    if description_length(other) >= description_length(rs) - rs.settings.resegment_evidence:
        return False
    _log.debug("re-segmented %d points: %d primitives -> %d", rs.n, len(rs.regions),
               len(other.regions))
    adopt(rs, other)
    return True


def adopt(rs: RegionSet, other: RegionSet) -> None:
    """Take the regions of ``other`` (the same points), each under the id of the old region
    it shares the most points with (fresh ids for the rest); every adopted region gets a
    version above all old ones (no stale snapshot or failed trial matches it)."""
    pairs = sorted(
        ((len(set(r.indices) & set(o.indices)), o.id, r.id)
         for r in other.regions.values() for o in rs.regions.values()),
        reverse=True,
    )
    ids: dict[int, int] = {}
    for shared, old, new in pairs:
        if shared and new not in ids and old not in ids.values():
            ids[new] = old
    version = 1 + max(r.version for r in rs.regions.values())
    regions: dict[int, Region] = {}
    assign = np.full(rs.assign.shape, -1, dtype=np.int64)
    for r in sorted(other.regions.values(), key=lambda r: r.id):
        if r.id not in ids:
            ids[r.id] = rs.next_id
            rs.next_id += 1
        rid = ids[r.id]
        regions[rid] = Region(rid, r.fit, list(r.indices), r.selected_at, version,
                              [*r.history, f"resegmented@{rs.n}"])
        assign[r.indices] = rid
    rs.regions, rs.assign = regions, assign
    rs.tried.clear()
    rs.dropped |= other.dropped
    rs.consensus_at = other.consensus_at
