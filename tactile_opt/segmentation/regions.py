"""The region set of the fit-and-grow map: stored points, regions, and how a region grows.

:class:`RegionSet` is the mutable state behind :class:`~tactile_opt.segmentation.MapState`:
the de-duplicated touch points, the primitive id of each (``-1``: unexplained), the regions
(:class:`Region`: a fit and its supporting points) and the memory of what failed (seed
groups, merges, dropped cylinders) so that it is not tried again. Its methods are the
mechanics every step of the map uses:

* the *gate* (:meth:`RegionSet.gated`): which points a region explains;
* growth (:meth:`RegionSet.update`): refit (warm, with a new model choice each time the
  support grew by ``reselect_growth``), release the members beyond ``release_factor`` gates,
  absorb the unexplained points the refit explains, until stable; then merge around;
* seeds (:meth:`RegionSet.seed_around`): the nearest unexplained points of a point, fitted
  at the strict seed level.

The consolidation passes (:mod:`~tactile_opt.segmentation.consolidation`), merging
(:mod:`~tactile_opt.segmentation.merging`) and the trial joins
(:mod:`~tactile_opt.segmentation.trial_joins`) work on a region set.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import TactileOptError
from tactile_opt.fitting import FitResult, fit
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.fitting.prediction import prediction_std
from tactile_opt.segmentation.merging import merge_around
from tactile_opt.segmentation.seeds import nearest_neighbours, seed_fit, simplest_explaining
from tactile_opt.segmentation.settings import MapSettings

__all__ = ["Region", "RegionSet"]

_log = logging.getLogger(__name__)

#: Initial capacity of the point buffers (doubled when full).
INITIAL_CAPACITY = 16


@dataclass(eq=False)
class Region:
    """Mutable record of one primitive under construction.

    Attributes
    ----------
    id : int
        Primitive id.
    fit : FitResult
        Its current (free) fit.
    indices : list of int
        Supporting points (indices into the region set's points).
    selected_at : int
        Support at the last model choice.
    version : int
        Incremented by every change (snapshots and failed trials are keyed by it).
    history : list of str
        What happened to it (kind changes, merges, splits), for debugging.
    """

    id: int
    fit: FitResult
    indices: list[int]
    selected_at: int
    version: int = 0
    history: list[str] = field(default_factory=list)


class RegionSet:
    """Stored points and regions of one map (mutable; see the module docstring).

    Parameters
    ----------
    settings : MapSettings
        The map's settings.
    """

    def __init__(self, settings: MapSettings) -> None:
        self.settings = settings
        self.pts = np.empty((INITIAL_CAPACITY, 3))
        self.assign = np.full(INITIAL_CAPACITY, -1, dtype=np.int64)
        self.nn = np.full(INITIAL_CAPACITY, np.inf)  # nearest-neighbour distance of each point
        self.n = 0
        self.regions: dict[int, Region] = {}
        self.next_id = 0
        self.rejected: set[tuple[int, ...]] = set()  # seed groups that failed
        self.tried: set[tuple] = set()  # merges and simplifications that failed
        self.dropped: set[tuple[int, ...]] = set()  # point sets of dropped small cylinders
        self.rng = np.random.default_rng(settings.seed)
        self.consensus_at = 0  # unexplained points at the last failed consensus search
        self.resegment_at = settings.small_region * settings.seed_size  # next batch check

    # -- storage -------------------------------------------------------------------------------
    @property
    def points(self) -> FloatArray:
        """The stored points, shape (n, 3) [m] (a view: do not write)."""
        return self.pts[: self.n]

    def unexplained(self) -> np.ndarray:
        """Indices of the points no region holds."""
        return np.flatnonzero(self.assign[: self.n] < 0)

    @property
    def reach(self) -> float:
        """Current proximity radius [m] (fixed, or adaptive to the point spacing)."""
        s = self.settings
        if s.reach is not None:
            return s.reach
        nn = self.nn[: self.n]
        nn = nn[np.isfinite(nn)]
        if nn.size == 0:
            return s.min_reach
        return max(s.min_reach, s.reach_factor * float(np.median(nn)))

    def append(self, p: FloatArray) -> int:
        """Store point ``p`` (unexplained) and return its index."""
        if self.n == self.pts.shape[0]:
            size = 2 * self.n
            self.pts = np.resize(self.pts, (size, 3))
            self.assign = np.concatenate([self.assign, np.full(self.n, -1, dtype=np.int64)])
            self.nn = np.concatenate([self.nn, np.full(self.n, np.inf)])
        idx = self.n
        self.pts[idx] = p
        self.assign[idx] = -1
        if idx:
            d = np.linalg.norm(self.pts[:idx] - p, axis=1)
            self.nn[idx] = float(d.min())
            np.minimum(self.nn[:idx], d, out=self.nn[:idx])
        else:
            self.nn[idx] = np.inf
        self.n += 1
        return idx

    def duplicate_of(self, p: FloatArray) -> int | None:
        """Index of a stored point within ``duplicate_distance`` of ``p``, or None."""
        if self.n == 0:
            return None
        d = np.linalg.norm(self.pts[: self.n] - p, axis=1)
        i = int(np.argmin(d))
        return i if d[i] <= self.settings.duplicate_distance else None

    # -- regions -------------------------------------------------------------------------------
    def new_region(self, indices: np.ndarray, result: FitResult) -> int:
        """A new region of the points ``indices`` with fit ``result``; its id."""
        rid = self.next_id
        self.next_id += 1
        self.regions[rid] = Region(rid, result, [int(i) for i in indices], len(indices))
        self.assign[indices] = rid
        return rid

    def dissolve(self, region: Region) -> None:
        """Remove ``region``; its points become unexplained."""
        self.assign[np.asarray(region.indices, dtype=np.int64)] = -1
        del self.regions[region.id]

    def too_small(self, region: Region) -> bool:
        """Whether ``region`` has at most ``dof + dissolve_margin`` points (it cannot stand)."""
        return len(region.indices) <= kind_spec(region.fit.kind).dof + self.settings.dissolve_margin

    def settle(self, region: Region) -> None:
        """After points moved: dissolve ``region`` if :meth:`too_small`, else update it."""
        if region.id not in self.regions:
            return
        if self.too_small(region):
            self.dissolve(region)
        else:
            self.update(region.id)

    # -- gating --------------------------------------------------------------------------------
    def gated(self, region: Region, pts: FloatArray, reach: float) -> tuple[np.ndarray, FloatArray]:
        """Mask of ``pts`` explained by ``region`` and their distance to its nearest support.

        The gate is ``gate·√(σ² + s²)``, ``s`` the standard deviation of the predicted surface
        distance at the point (:func:`~tactile_opt.fitting.prediction.prediction_std`; at most
        ``prediction_cap·σ``) — a small region's surface is uncertain far from its points. A
        point must also be within ``reach`` of a supporting point, or where the fit predicts
        its surface to ``extrapolation_std·σ`` (a long, well-fitted bore claims its far
        touches).
        """
        s = self.settings
        d = np.abs(region.fit.primitive.signed_distance(pts))
        sup = self.pts[region.indices]
        near = np.min(np.linalg.norm(pts[:, None, :] - sup[None, :, :], axis=2), axis=1)
        cand = d <= s.widest_gate
        std = np.zeros(d.shape)
        look = cand & ((d > s.gate_width) | (near > reach))
        if np.any(look):
            std[look] = prediction_std(region.fit, pts[look])
        lim = s.gate * np.sqrt(s.sigma**2 + np.minimum(std, s.prediction_cap * s.sigma) ** 2)
        reachable = (near <= reach) | (std <= s.extrapolation_std * s.sigma)
        return cand & (d <= lim) & reachable, near

    def normalised_distance(self, region: Region, pts: FloatArray) -> FloatArray:
        """``|d|/√(σ² + s²)`` of ``pts`` to ``region`` (``s`` capped as in the gate)."""
        s = self.settings
        d = np.abs(region.fit.primitive.signed_distance(pts))
        std = np.minimum(prediction_std(region.fit, pts), s.prediction_cap * s.sigma)
        return d / np.sqrt(s.sigma**2 + std * std)

    def explained_elsewhere(self, rid: int, pts: FloatArray, reach: float) -> np.ndarray:
        """Mask of ``pts`` that a region other than ``rid`` explains (its gate)."""
        shared = np.zeros(pts.shape[0], dtype=bool)
        for q in self.regions.values():
            if q.id != rid:
                shared |= self.gated(q, pts, reach)[0]
        return shared

    def best_region(self, p: FloatArray) -> int | None:
        """The region whose gate explains point ``p`` with the nearest support, or None."""
        reach = self.reach
        best, best_near = None, np.inf
        for rid, region in self.regions.items():
            ok, near = self.gated(region, p[None, :], reach)
            if ok[0] and near[0] < best_near:
                best, best_near = rid, float(near[0])
        return best

    # -- growth --------------------------------------------------------------------------------
    def join(self, rid: int, idx: int) -> None:
        """Give point ``idx`` to region ``rid`` and update it."""
        self.assign[idx] = rid
        self.regions[rid].indices.append(idx)
        self.update(rid)

    def refit(self, region: Region) -> None:
        """Refit ``region`` warm; a new model choice when its support grew enough (the points
        the chosen kind does not explain are released)."""
        s = self.settings
        pts = self.pts[region.indices]
        n = len(region.indices)
        try:
            if n >= s.reselect_growth * region.selected_at:
                region.selected_at = n
                kinds = s.kinds if region.fit.kind in s.kinds else (*s.kinds, region.fit.kind)
                chosen = simplest_explaining(
                    pts, kinds, s.sigma, max_release=s.merge_release,
                    initial={region.fit.kind: region.fit},
                )
                if chosen is None or chosen[1].size < n:
                    chosen = self._larger(pts, kinds) or chosen
                if chosen is None:
                    result = fit(pts, region.fit.kind, sigma=s.sigma, initial=region.fit)
                else:
                    result, kept = chosen
                    if kept.size < n:  # release the points the simpler kind does not explain
                        idx = np.asarray(region.indices)
                        self.assign[np.setdiff1d(idx, idx[kept])] = -1
                        region.indices = [int(i) for i in idx[kept]]
            else:
                result = fit(pts, region.fit.kind, sigma=s.sigma, initial=region.fit)
        except TactileOptError as exc:
            _log.debug("refit of primitive %d failed: %s", region.id, exc)
            return
        if result.kind != region.fit.kind:
            region.history.append(f"{region.fit.kind}->{result.kind}@{n}")
        region.fit = result
        region.version += 1

    def _larger(self, pts: FloatArray, kinds: Sequence[str]) -> tuple[FitResult, Any] | None:
        """A kind of ``replacement_kinds`` beyond the map's own ``kinds`` that explains *all*
        of a region's points, when none of its own kinds does without releasing some: an
        oval bore grown as one cylinder, whose touches the cylinder explains only by
        shedding the ones at the ends of the oval's axes (the replacement pass joins pairs
        of pieces, and never sees a single one)."""
        s = self.settings
        larger = tuple(k for k in s.replacement_kinds if k not in kinds)
        if not larger:
            return None
        return simplest_explaining(pts, larger, s.sigma, max_release=0.0)

    def release(self, region: Region) -> bool:
        """Release the members farther than ``release_factor`` gates from the fit."""
        res = np.abs(region.fit.primitive.signed_distance(self.pts[region.indices]))
        bad = res > self.settings.release_factor * self.settings.gate_width
        if not bad.any():
            return False
        idx = np.asarray(region.indices)
        self.assign[idx[bad]] = -1
        region.indices = [int(i) for i in idx[~bad]]
        return True

    def absorb(self, region: Region) -> bool:
        """Give ``region`` the unexplained points its gate explains."""
        pool = self.unexplained()
        if pool.size == 0:
            return False
        ok, _ = self.gated(region, self.pts[pool], self.reach)
        if not ok.any():
            return False
        take = pool[ok]
        self.assign[take] = region.id
        region.indices.extend(int(i) for i in take)
        return True

    def update(self, rid: int) -> None:
        """Refit, release, absorb until stable; then merge around ``rid``."""
        region = self.regions[rid]
        for _ in range(self.settings.update_rounds):
            self.refit(region)
            released = self.release(region)
            if len(region.indices) <= kind_spec(region.fit.kind).dof:
                self.dissolve(region)
                return
            absorbed = self.absorb(region)
            if not (released or absorbed):
                break
        merge_around(self, rid)

    def seed_around(self, idx: int) -> int | None:
        """Try a seed of the unexplained points nearest point ``idx``; grow it if accepted."""
        s = self.settings
        pool = self.unexplained()
        if pool.size < s.seed_size:
            return None
        near = np.linalg.norm(self.pts[pool] - self.pts[idx], axis=1) <= s.seed_reach * self.reach
        pool = pool[near]
        if pool.size < s.seed_size:
            return None
        group = nearest_neighbours(self.pts, idx, pool, s.seed_size + s.seed_extra)
        key = tuple(sorted(int(i) for i in group))
        if key in self.rejected:
            return None
        seeded = seed_fit(self.pts[group], s.kinds, s.sigma, s.seed_size - 1)
        if seeded is None:
            self.rejected.add(key)
            return None
        result, kept = seeded
        if tuple(sorted(int(i) for i in group[kept])) in self.dropped:
            self.rejected.add(key)
            return None
        rid = self.new_region(group[kept], result)
        self.update(rid)
        return rid if rid in self.regions else None
