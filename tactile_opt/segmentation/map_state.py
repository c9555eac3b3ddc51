"""The incremental map: touches added one at a time, segmented by fit and grow.

:class:`MapState` is **mutable and owned by one run** (one exploration loop): ``add`` changes it
in place; everything it hands out (:class:`MapUpdate`, :class:`MappedPrimitive`, arrays) is an
immutable snapshot. It is not thread-safe.

One ``add`` does, in order:

1. validate the point (NaN raises :class:`~tactile_opt.errors.InvalidInputError`); a point
   within ``duplicate_distance`` of a stored one is a *duplicate*: it is not stored again and the
   update reports the stored point's index (``MapUpdate.duplicate``);
2. *gate* it against every primitive: explained when ``|d| <= gate·σ`` (``d`` its geometric
   distance to the surface) **and** within ``reach`` of one of the primitive's supporting points
   (primitives are infinite surfaces; the proximity test keeps a far wall from being claimed by
   an intersecting one). Among several, the primitive with the nearest support wins;
3. if explained, the primitive is refitted warm-started from its previous fit; every time its
   support has grown by half since the last model choice, every kind is refitted
   (:func:`~tactile_opt.fitting.fit_best`) and the kind may change; members now farther than
   ``1.5·gate·σ`` are released; unexplained points the refitted primitive now explains are
   absorbed; primitives one surface explains are merged (the older id is kept);
   a point beyond ``reach`` whose gate fails only because the fit's extrapolation is a few σ
   uncertain there is claimed by a *trial refit*: by a region of ``TRIAL_SUPPORT`` points
   when the refit with it is consistent (``MapState._trial_region``), or together with
   other such unexplained points by a seed-sized region (``MapState._trial_group``; one far
   touch could bend a small patch's fit, two or more at different places cannot) — a bore
   touched again far along its axis joins its primitive instead of seeding a new one;
4. if not explained, the point waits with the other unexplained points; when ``seed_size`` of
   them lie within ``reach`` of it, they form a seed: every kind is fitted and the BIC winner,
   if consistent with the noise (χ² test), becomes a new primitive that then grows as in 3.

Every ``CONSOLIDATE_EVERY`` touches (and at every new primitive) a consolidation pass gives
points to the primitive that explains them best, merges, hands over and simplifies regions,
re-chooses the kind of small or duplicate cylinders, splits tangent sphere caps off cylinders,
re-seeds, and searches the unexplained points for a *sample-consensus* seed
(:mod:`~tactile_opt.segmentation.sampling`): a sparse wall whose touches are never each other's
nearest neighbours (a lateral bore's 8–14 touches over 2 m) still forms a seed.

Constrained relations (:mod:`~tactile_opt.segmentation.relations`) are applied lazily, when
:attr:`MapState.primitives` is read, and cached until their primitives change.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_positive, as_vector3, frozen
from tactile_opt.errors import InvalidInputError, TactileOptError, UnknownNameError
from tactile_opt.fitting import (
    DEFAULT_KINDS,
    ConstrainedFitResult,
    FitResult,
    bic,
    fit,
)
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.geometry import Cylinder
from tactile_opt.segmentation.mapped import MappedPrimitive, dimension_std
from tactile_opt.segmentation.relations import RELATIONS, detect_relation
from tactile_opt.segmentation.sampling import MAX_DOF, sample_consensus
from tactile_opt.segmentation.seeds import (
    _robust_inliers,
    consistent,
    nearest_neighbours,
    seed_fit,
    simplest_explaining,
)
from tactile_opt.segmentation.tangency import axial_side, tangent_split

__all__ = ["MapState", "MapUpdate"]

_log = logging.getLogger(__name__)

#: Smallest proximity radius of the adaptive ``reach`` [m].
MIN_REACH = 0.1
#: The adaptive ``reach`` is this many times the median nearest-neighbour spacing.
REACH_FACTOR = 3.0
#: Support growth factor that triggers a new model choice of a primitive.
RESELECT_GROWTH = 1.5
#: Members farther than this many gates from their refitted primitive are released.
RELEASE_FACTOR = 1.5
#: Largest predicted-distance standard deviation added to the gate, in σ.
PREDICTION_CAP = 1.0
#: Seed points are drawn within this many ``reach`` of the seed point.
SEED_REACH = 3.0
#: A seed starts from ``seed_size + SEED_EXTRA`` nearest points and is trimmed.
SEED_EXTRA = 2
#: A merge may release at most this fraction of the union as outliers.
MERGE_RELEASE = 0.1
#: Beyond ``reach`` a primitive explains a point only where its predicted surface distance
#: has a standard deviation of at most this many σ.
EXTRAPOLATION_STD = 1.5
#: Beyond the gate, a region of at least ``TRIAL_SUPPORT`` points may still claim a new point
#: by a *trial refit* (see ``MapState._trial_region``): where its prediction is informative
#: (standard deviation at most ``TRIAL_STD``·σ) and the point agrees with it, and the union
#: refit explains every member within the gate with χ²/dof at most ``TRIAL_CHI2``.
TRIAL_SUPPORT = 12
TRIAL_STD = 5.0
TRIAL_CHI2 = 2.0
TRIAL_UNAMBIGUOUS = True
#: A region of at least ``GROUP_SUPPORT`` points may claim two or more far unexplained points
#: together (``MapState._trial_group``) where its prediction's standard deviation is at most
#: ``GROUP_STD``·σ (None: never).
GROUP_SUPPORT: int | None = 8
GROUP_STD = 10.0
#: A point moves to another primitive when it is nearer by this many (normalised) σ.
REASSIGN_MARGIN = 0.5
#: Relative radius difference (and centre offset from the axis, in radii) below which a
#: sphere and a cylinder are treated as tangent when assigning points near the tangency.
TANGENT_SLACK = 0.1
#: The incremental map consolidates (merges, hands over, re-seeds) every this many touches,
#: and whenever a primitive is created.
CONSOLIDATE_EVERY = 5
#: The incremental map retries sample-consensus seeds only when the unexplained points have
#: grown by this factor since the last failed search (the batch ``segment`` always searches).
CONSENSUS_GROWTH = 1.25
#: A consensus seed needs ``seed_size`` points, of which ``seed_size − CONSENSUS_SHORT``
#: unexplained (the others are taken from the primitives that held them, e.g. a top plate's
#: touch on the rim that the body cylinder also explains).
CONSENSUS_SHORT = 2
#: ... and it may take at most this many points from other primitives.
CONSENSUS_OTHERS = 1
#: While no primitive holds ``SMALL_REGION·seed_size`` points, an incremental consensus seed
#: must explain at least this fraction of the unexplained points (see
#: ``MapState._established``).
CONSENSUS_MAJORITY = 0.5
#: Cylinder regions with fewer points must own ``seed_size − CONSENSUS_SHORT`` points that no
#: other primitive explains (see ``MapState._drop_unsupported``).
SMALL_CYLINDER = 12
#: Largest axis angle [rad] of two cylinder regions treated as the same cylinder.
DUPLICATE_ANGLE = np.deg2rad(10.0)
#: Cylinder regions with fewer than this many seed sizes of points are re-chosen with the
#: simpler kinds (see ``MapState._rechoose_duplicates``).
SMALL_REGION = 2
#: The incremental map is re-segmented as a batch (see ``MapState._resegment``) when its
#: points reach ``SMALL_REGION·seed_size`` and every time they have grown by this factor since.
RESEGMENT_GROWTH = 2.0
#: ... and the batch replaces it when it has fewer primitives and its description length is
#: lower by more than this (χ² units: 10 is "very strong" evidence on the BIC scale).
RESEGMENT_EVIDENCE = 10.0


@dataclass(frozen=True)
class MapUpdate:
    """What one :meth:`MapState.add` did.

    Attributes
    ----------
    index : int
        Index of the point in :attr:`MapState.points` (of the stored twin for a duplicate).
    primitive_id : int or None
        Primitive of the point after the update (None: unexplained, an outlier for now).
    known : bool
        The point was explained, within the noise gate, by a primitive that existed *before*
        this add.
    new_primitive : bool
        The add created a primitive (a seed grew around the point).
    compute_time : float
        Wall time of the add [s].
    duplicate : bool
        The point duplicated a stored one and was not stored again.
    """

    index: int
    primitive_id: int | None
    known: bool
    new_primitive: bool
    compute_time: float
    duplicate: bool = False


@dataclass(eq=False)
class _Region:
    """Internal mutable record of one primitive under construction."""

    id: int
    fit: FitResult
    indices: list[int]
    selected_at: int
    version: int = 0
    history: list[str] = field(default_factory=list)


def _prediction_std(result: FitResult, pts: FloatArray) -> FloatArray:
    """Standard deviation of the distance of ``pts`` to the fitted surface, ``√(g Σ gᵀ)`` with
    ``g = ∂d/∂params`` by central differences, shape (N,) [m] (``inf`` if Σ is not finite)."""
    cov = result.covariance
    if not np.all(np.isfinite(cov)):
        return np.full(pts.shape[0], np.inf)
    prim = result.primitive
    theta = prim.to_params()
    grads = np.empty((pts.shape[0], theta.size))
    for j in range(theta.size):
        h = 1e-6 * max(1.0, abs(theta[j]))
        up, dn = theta.copy(), theta.copy()
        up[j] += h
        dn[j] -= h
        try:
            grads[:, j] = (
                type(prim).from_params(up).signed_distance(pts)
                - type(prim).from_params(dn).signed_distance(pts)
            ) / (2 * h)
        except TactileOptError:
            grads[:, j] = 0.0
    var = np.einsum("ij,jk,ik->i", grads, cov, grads)
    return np.sqrt(np.maximum(var, 0.0))


def _as_point(point: object) -> FloatArray:
    from tactile_opt.probing.touch import Touch

    if isinstance(point, Touch):  # the measured point only: never the ground-truth fields
        return np.array(point.point, dtype=float)
    return np.array(as_vector3(point, "map point"), dtype=float)  # type: ignore[arg-type]


class MapState:
    """The incremental fit-and-grow map of one exploration run (mutable, owned by the run).

    Parameters
    ----------
    sigma : float
        Touch noise standard deviation [m] (1 mm in the paper's simulations).
    kinds : sequence of str
        Primitive kinds the map may use.
    tolerance : float
        Default relative tolerance of :meth:`is_identified` (1 %).
    gate : float
        Noise gate in standard deviations: a point is explained by a primitive when
        ``|d| <= gate·σ`` (and near its support).
    seed_size : int
        Number of nearby unexplained points that form a seed.
    reach : float, optional
        Proximity radius [m]: a point joins a primitive only within ``reach`` of one of its
        supporting points. Default: adaptive, ``max(0.1 m, 3 × median nearest-neighbour
        spacing)``.
    min_support : int
        Supporting points a primitive needs before the truth-free rule considers it.
    duplicate_distance : float
        Points closer than this to a stored point are duplicates and merged [m].
    seed : int
        Seed of the map's own :class:`numpy.random.Generator` (the draws of the
        sample-consensus seeds, :mod:`~tactile_opt.segmentation.sampling`).

    Examples
    --------
    >>> import numpy as np
    >>> from tactile_opt.geometry import Plane
    >>> pts = Plane([0, 0, 0], [0, 0, 1]).sample(np.random.default_rng(0), 12)
    >>> m = MapState(sigma=0.001)
    >>> ups = [m.add(p) for p in pts]
    >>> [p.kind for p in m.primitives], ups[-1].known
    (['plane'], True)
    """

    def __init__(
        self,
        sigma: float,
        *,
        kinds: Sequence[str] = DEFAULT_KINDS,
        tolerance: float = 0.01,
        gate: float = 3.0,
        seed_size: int = 8,
        reach: float | None = None,
        min_support: int = 10,
        duplicate_distance: float = 1e-6,
        seed: int = 0,
    ) -> None:
        self.sigma = as_positive(sigma, "MapState sigma")
        kinds = tuple(kinds)
        if not kinds:
            raise InvalidInputError("MapState kinds must name at least one primitive kind")
        for k in kinds:
            kind_spec(k)
        self.kinds = kinds
        self.tolerance = as_positive(tolerance, "MapState tolerance")
        self.gate = as_positive(gate, "MapState gate")
        if int(seed_size) != seed_size or seed_size < 4:
            raise InvalidInputError(f"MapState seed_size must be an integer >= 4, got {seed_size}")
        self.seed_size = int(seed_size)
        self._reach = None if reach is None else as_positive(reach, "MapState reach")
        if int(min_support) != min_support or min_support < 1:
            raise InvalidInputError(
                f"MapState min_support must be a positive integer, got {min_support}"
            )
        self.min_support = int(min_support)
        self.duplicate_distance = float(duplicate_distance)
        if not np.isfinite(self.duplicate_distance) or self.duplicate_distance < 0:
            raise InvalidInputError(
                f"MapState duplicate_distance must be finite and >= 0, got {duplicate_distance}"
            )
        self._pts = np.empty((16, 3))
        self._assign = np.full(16, -1, dtype=np.int64)
        self._nn = np.full(16, np.inf)
        self._n = 0
        self._regions: dict[int, _Region] = {}
        self._next_id = 0
        self._mapped: dict[int, tuple[int, MappedPrimitive]] = {}
        self._joint: dict[tuple, ConstrainedFitResult | None] = {}
        self._rejected: set[tuple[int, ...]] = set()  # seed groups that failed
        self._tried: set[tuple] = set()  # merges and simplifications that failed
        self._dropped: set[tuple[int, ...]] = set()  # point sets of dropped small cylinders
        self._seed = int(seed)
        self._rng = np.random.default_rng(seed)
        self._consensus_at = 0  # unexplained points at the last failed consensus search
        self._resegment_at = SMALL_REGION * self.seed_size  # points of the next batch check

    # -- read access ---------------------------------------------------------------------------
    @property
    def n_points(self) -> int:
        """Number of stored points."""
        return self._n

    @property
    def points(self) -> FloatArray:
        """Stored touch points, shape (N, 3) [m] (a read-only copy)."""
        return frozen(self._pts[: self._n].copy())

    @property
    def assignment(self) -> np.ndarray:
        """Primitive id of every point, -1 for unexplained points, shape (N,) (a copy)."""
        out = self._assign[: self._n].copy()
        out.setflags(write=False)
        return out

    @property
    def reach(self) -> float:
        """Current proximity radius [m] (fixed, or adaptive to the point spacing)."""
        if self._reach is not None:
            return self._reach
        nn = self._nn[: self._n]
        nn = nn[np.isfinite(nn)]
        if nn.size == 0:
            return MIN_REACH
        return max(MIN_REACH, REACH_FACTOR * float(np.median(nn)))

    @property
    def primitives(self) -> tuple[MappedPrimitive, ...]:
        """The mapped primitives, by increasing id (relations applied; cached snapshots)."""
        base = {rid: self._mapped_base(r) for rid, r in sorted(self._regions.items())}
        return tuple(self._with_relations(base).values())

    def primitive(self, id: int) -> MappedPrimitive:
        """The primitive ``id`` (:class:`~tactile_opt.errors.UnknownNameError` if none)."""
        for mp in self.primitives:
            if mp.id == id:
                return mp
        raise UnknownNameError("primitive id", id, [str(i) for i in sorted(self._regions)])

    def primitive_of_point(self, index: int) -> MappedPrimitive | None:
        """The primitive point ``index`` supports, None if it is unexplained."""
        if not (-self._n <= int(index) < self._n):
            raise InvalidInputError(
                f"point index {index} out of range for a map of {self._n} points"
            )
        rid = int(self._assign[int(index) % self._n])
        return None if rid < 0 else self.primitive(rid)

    def explains(self, point: ArrayLike) -> MappedPrimitive | None:
        """Which existing primitive explains ``point`` (the gate of ``add``; no update)."""
        rid = self._best_region(_as_point(point))
        return None if rid is None else self.primitive(rid)

    def is_identified(self, id: int, tolerance: float | None = None) -> bool:
        """Truth-free identification of primitive ``id``, its intervals simultaneous with every
        check of the map (as :func:`~tactile_opt.segmentation.truth_free_status`); see
        :func:`~tactile_opt.segmentation.identification.primitive_identification`."""
        from tactile_opt.segmentation.identification import (
            family_size,
            primitive_identification,
        )

        tol = self.tolerance if tolerance is None else as_positive(tolerance, "tolerance")
        family = family_size(self.primitives)
        return primitive_identification(
            self.primitive(id), tol, self.min_support, family
        ).identified

    # -- updates -------------------------------------------------------------------------------
    def add(self, point: ArrayLike) -> MapUpdate:
        """Add one touch and update the segmentation (see the module docstring).

        Parameters
        ----------
        point : (3,) array_like or Touch
            Measured tip position [m]; of a :class:`~tactile_opt.probing.Touch` only
            ``touch.point`` is read.

        Raises
        ------
        InvalidInputError
            Wrong shape or a non-finite coordinate.
        """
        t0 = time.perf_counter()
        p = _as_point(point)
        dup = self._duplicate_of(p)
        if dup is not None:
            rid = int(self._assign[dup])
            return MapUpdate(dup, None if rid < 0 else rid, rid >= 0, False,
                             time.perf_counter() - t0, duplicate=True)
        idx = self._append(p)
        rid = self._best_region(p)
        new = known = False
        try:
            if rid is None:
                trial = self._trial_region(p)
                if trial is not None:
                    rid = trial[0]
                    self._regions[rid].fit = trial[1]
                    self._regions[rid].version += 1
                elif GROUP_SUPPORT is not None:
                    group = self._trial_group(idx)
                    if group is not None:
                        gid, res, members = group
                        region = self._regions[gid]
                        others = [int(i) for i in members if int(i) != idx]
                        self._assign[others] = gid
                        region.indices.extend(others)
                        region.fit = res
                        region.version += 1
                        rid = gid
            known = rid is not None
            if rid is not None:
                self._assign[idx] = rid
                self._regions[rid].indices.append(idx)
                self._update(rid)
            else:
                new = self._seed_around(idx) is not None
            if new or self._n % CONSOLIDATE_EVERY == 0:
                self._consolidate()
            if self._n >= self._resegment_at:
                self._resegment_at = int(np.ceil(RESEGMENT_GROWTH * self._n))
                self._resegment()
        except TactileOptError as exc:  # never crash a sweep: leave the point unexplained
            _log.warning("map update for point %d failed: %s", idx, exc)
        out = int(self._assign[idx])
        return MapUpdate(idx, None if out < 0 else out, known, new, time.perf_counter() - t0)

    def extend(self, points: ArrayLike) -> list[MapUpdate]:
        """``add`` every row of ``points`` (N, 3) in order."""
        arr = np.asarray(points, dtype=float)
        if arr.ndim != 2 or arr.shape[1:] != (3,):
            raise InvalidInputError(f"points must have shape (N, 3), got {arr.shape}")
        return [self.add(p) for p in arr]

    def _segment_stored(self) -> None:
        """Batch fit and grow of the stored points (all unexplained): seeds in order of
        compactness (each point's ``seed_size``-nearest radius), then a full consolidation."""
        k = self.seed_size
        if self._n < k:
            return
        stored = self._pts[: self._n]
        dist = np.linalg.norm(stored[:, None, :] - stored[None, :, :], axis=2)
        radius = np.sort(dist, axis=1)[:, k - 1]
        for i in np.argsort(radius, kind="stable"):
            if self._assign[i] < 0:
                self._seed_around(int(i))
        self._consolidate(full=True)

    def _description_length(self) -> float:
        """BIC of the segmentation in χ² units: ``Σ_regions (Σ d²/σ² + dof·ln N)`` plus
        ``gate²`` per unexplained point (the cost of a point released by a merge)."""
        n = max(self._n, 2)
        total = self.gate**2 * self._unexplained().size
        for r in self._regions.values():
            d = r.fit.primitive.signed_distance(self._pts[r.indices])
            total += float(d @ d) / self.sigma**2 + r.fit.dof * np.log(n)
        return total

    def _resegment(self) -> bool:
        """Replace the map by a batch segmentation of its points when that is the better and
        more economical description.

        The incremental map seeds on the touches it has: while they are few, a seed's nearest
        neighbours span the walls that meet (a bore, its cap, its top plate) and five
        cylinder parameters bend through 8 touches of two or three walls within the noise (3
        residual degrees of freedom: the χ² test has no power). Such a chance region stays
        consistent as it grows, so no pass of the consolidation undoes it, and the true walls'
        touches end up divided among several. The batch seeds on all the touches at once, the
        most compact neighbourhoods first (single walls once touches are dense). Its result
        replaces the map when it has fewer primitives and a description length
        (:meth:`_description_length`) lower by ``RESEGMENT_EVIDENCE``; a replaced region keeps
        the id of the old region it shares the most points with.
        """
        if len(self._regions) < 2:
            return False
        seed = int(np.random.SeedSequence([self._seed, self._n]).generate_state(1)[0])
        other = MapState(self.sigma, kinds=self.kinds, tolerance=self.tolerance, gate=self.gate,
                         seed_size=self.seed_size, reach=self._reach,
                         min_support=self.min_support,
                         duplicate_distance=self.duplicate_distance, seed=seed)
        for p in self._pts[: self._n]:
            other._append(p)
        other._segment_stored()
        if len(other._regions) >= len(self._regions):
            return False
        if other._description_length() >= self._description_length() - RESEGMENT_EVIDENCE:
            return False
        _log.debug("re-segmented %d points: %d primitives -> %d", self._n,
                   len(self._regions), len(other._regions))
        self._adopt(other)
        return True

    def _adopt(self, other: MapState) -> None:
        """Take the regions of ``other`` (the same points), each under the id of the old region
        it shares the most points with (fresh ids for the rest)."""
        pairs = sorted(
            ((len(set(r.indices) & set(o.indices)), o.id, r.id)
             for r in other._regions.values() for o in self._regions.values()),
            reverse=True,
        )
        ids: dict[int, int] = {}
        for shared, old, new in pairs:
            if shared and new not in ids and old not in ids.values():
                ids[new] = old
        version = 1 + max(r.version for r in self._regions.values())
        regions: dict[int, _Region] = {}
        assign = np.full(self._assign.shape, -1, dtype=np.int64)
        for r in sorted(other._regions.values(), key=lambda r: r.id):
            if r.id not in ids:
                ids[r.id] = self._next_id
                self._next_id += 1
            rid = ids[r.id]
            regions[rid] = _Region(rid, r.fit, list(r.indices), r.selected_at, version,
                                   [*r.history, f"resegmented@{self._n}"])
            assign[r.indices] = rid
        self._regions, self._assign = regions, assign
        self._mapped.clear()
        self._joint.clear()
        self._tried.clear()
        self._dropped |= other._dropped
        self._consensus_at = other._consensus_at

    # -- internals: storage --------------------------------------------------------------------
    def _append(self, p: FloatArray) -> int:
        if self._n == self._pts.shape[0]:
            size = 2 * self._n
            self._pts = np.resize(self._pts, (size, 3))
            self._assign = np.concatenate([self._assign, np.full(self._n, -1, dtype=np.int64)])
            self._nn = np.concatenate([self._nn, np.full(self._n, np.inf)])
        idx = self._n
        self._pts[idx] = p
        self._assign[idx] = -1
        if idx:
            d = np.linalg.norm(self._pts[:idx] - p, axis=1)
            self._nn[idx] = float(d.min())
            np.minimum(self._nn[:idx], d, out=self._nn[:idx])
        else:
            self._nn[idx] = np.inf
        self._n += 1
        return idx

    def _duplicate_of(self, p: FloatArray) -> int | None:
        if self._n == 0:
            return None
        d = np.linalg.norm(self._pts[: self._n] - p, axis=1)
        i = int(np.argmin(d))
        return i if d[i] <= self.duplicate_distance else None

    def _unexplained(self) -> np.ndarray:
        return np.flatnonzero(self._assign[: self._n] < 0)

    # -- internals: gating ---------------------------------------------------------------------
    def _gated(
        self, region: _Region, pts: FloatArray, reach: float
    ) -> tuple[np.ndarray, FloatArray]:
        """Mask of ``pts`` explained by ``region`` and their distance to its nearest support.

        The gate is ``gate·√(σ² + s²)``, ``s`` the standard deviation of the predicted surface
        distance at the point (from the fit's covariance; at most ``PREDICTION_CAP·σ``) — a small
        region's surface is uncertain far from its points. A point must also be within
        ``reach`` of a supporting point, or where the fit predicts its surface to
        ``EXTRAPOLATION_STD·σ`` (a long, well-fitted bore claims its far touches).
        """
        d = np.abs(region.fit.primitive.signed_distance(pts))
        sup = self._pts[region.indices]
        near = np.min(np.linalg.norm(pts[:, None, :] - sup[None, :, :], axis=2), axis=1)
        cand = d <= self.gate * self.sigma * np.hypot(1.0, PREDICTION_CAP)
        s = np.zeros(d.shape)
        look = cand & ((d > self.gate * self.sigma) | (near > reach))
        if np.any(look):
            s[look] = _prediction_std(region.fit, pts[look])
        lim = self.gate * np.sqrt(self.sigma**2 + np.minimum(s, PREDICTION_CAP * self.sigma) ** 2)
        reachable = (near <= reach) | (s <= EXTRAPOLATION_STD * self.sigma)
        return cand & (d <= lim) & reachable, near

    def _best_region(self, p: FloatArray) -> int | None:
        reach = self.reach
        best, best_near = None, np.inf
        for rid, region in self._regions.items():
            ok, near = self._gated(region, p[None, :], reach)
            if ok[0] and near[0] < best_near:
                best, best_near = rid, float(near[0])
        return best

    def _trial_region(self, p: FloatArray) -> tuple[int, FitResult] | None:
        """The region that claims ``p`` by a trial refit, with the refit, or None.

        For a point no region's gate explains (typically a touch far along a bore from the
        touches that seeded it, where the fit's extrapolation is a few σ uncertain): every
        region of at least ``TRIAL_SUPPORT`` points whose predicted surface distance at ``p``
        has a standard deviation ``s <= TRIAL_STD·σ`` and agrees with it, ``|d| <= gate·√(σ² +
        s²)``, is refitted with ``p`` (warm-started); the refit must pass the χ² test with
        ``χ²/dof <= TRIAL_CHI2`` and explain every member and ``p`` within ``gate·σ``. Among
        several, the one with the smallest normalised ``|d|/√(σ² + s²)`` wins. Smaller or less
        certain regions are not tried: a seed-sized patch bends to fit any far point.

        The test is as wide as the prediction is uncertain: 0.4–0.7 m beyond a 16-touch
        stretch of a 0.115 m bore (``s`` ≈ 3–5σ) a touch 8 mm off the surface can still be
        claimed (``tests/segmentation/test_trial_joins.py`` measures it; the refit's checks
        hardly ever refuse a point inside the band). Such a point is consistent with what
        the fit knows there; its release later (``RELEASE_FACTOR``) is what removes it if the
        refit disagrees.
        """
        best: tuple[float, int, FitResult] | None = None
        wide = self.gate * self.sigma * np.hypot(1.0, TRIAL_STD)
        dist = {
            rid: abs(float(r.fit.primitive.signed_distance(p[None, :])[0]))
            for rid, r in self._regions.items()
        }
        if TRIAL_UNAMBIGUOUS and sum(d <= wide for d in dist.values()) > 1:
            return None  # near two surfaces (a seam): leave it to the gate and the seeds
        for rid, region in self._regions.items():
            if len(region.indices) < TRIAL_SUPPORT:
                continue
            d = dist[rid]
            if d > wide:
                continue
            s = float(_prediction_std(region.fit, p[None, :])[0])
            if not (s <= TRIAL_STD * self.sigma and d <= self.gate * np.hypot(self.sigma, s)):
                continue
            res = self._trial_refit(region, p[None, :])
            if res is None:
                continue
            z = d / float(np.hypot(self.sigma, s))
            if best is None or z < best[0]:
                best = (z, rid, res)
        return None if best is None else (best[1], best[2])

    def _trial_refit(self, region: _Region, extra: FloatArray) -> FitResult | None:
        """The warm refit of ``region`` with the points ``extra`` (K, 3), if it passes the
        trial joins' test: χ² consistent with χ²/dof at most ``TRIAL_CHI2`` and every member
        and new point within ``gate·σ``; None otherwise (or if the fit fails)."""
        pts = np.vstack([self._pts[region.indices], extra])
        try:
            res = fit(pts, region.fit.kind, sigma=self.sigma, initial=region.fit)
        except TactileOptError:
            return None
        dof = pts.shape[0] - res.dof
        if not consistent(res, self.sigma, dof) or res.cost > TRIAL_CHI2 * dof * self.sigma**2:
            return None
        if float(np.max(np.abs(res.primitive.signed_distance(pts)))) > self.gate * self.sigma:
            return None
        return res

    def _trial_group(self, idx: int) -> tuple[int, FitResult, np.ndarray] | None:
        """A region that claims point ``idx`` together with other unexplained points by a
        trial refit: ``(region id, refit, claimed point indices)`` or None.

        A seed-sized patch bends to fit one far point, so a single far touch is never joined
        to it (:meth:`_trial_region` needs ``TRIAL_SUPPORT`` points); but two or more far
        touches at different places that the patch's surface predicts within
        ``gate·√(σ² + s²)`` (``s <= GROUP_STD·σ``) and that one refit explains with every
        member within the gate are the same wall (a bore touched again farther along).
        Regions of at least ``GROUP_SUPPORT`` points are tried, the most points claimed wins.
        """
        pool = self._unexplained()
        if pool.size < 2:
            return None
        best: tuple[int, int, FitResult, np.ndarray] | None = None
        cand_pts = self._pts[pool]
        for rid, region in self._regions.items():
            if len(region.indices) < GROUP_SUPPORT:
                continue
            d = np.abs(region.fit.primitive.signed_distance(cand_pts))
            near = d <= self.gate * self.sigma * np.hypot(1.0, GROUP_STD)
            if not near[pool == idx].any() or np.count_nonzero(near) < 2:
                continue
            s = _prediction_std(region.fit, cand_pts[near])
            ok = (s <= GROUP_STD * self.sigma) & (d[near] <= self.gate * np.hypot(self.sigma, s))
            members = pool[near][ok]
            if idx not in members or members.size < 2:
                continue
            res = self._trial_refit(region, self._pts[members])
            if res is None:
                continue
            if best is None or members.size > best[0]:
                best = (int(members.size), rid, res, members)
        return None if best is None else (best[1], best[2], best[3])

    # -- internals: fit and grow ---------------------------------------------------------------
    def _new_region(self, indices: np.ndarray, result: FitResult) -> int:
        rid = self._next_id
        self._next_id += 1
        self._regions[rid] = _Region(rid, result, [int(i) for i in indices], len(indices))
        self._assign[indices] = rid
        return rid

    def _seed_around(self, idx: int) -> int | None:
        """Try a seed of the unexplained points nearest point ``idx``; grow it if accepted."""
        pool = self._unexplained()
        if pool.size < self.seed_size:
            return None
        near = np.linalg.norm(self._pts[pool] - self._pts[idx], axis=1) <= SEED_REACH * self.reach
        pool = pool[near]
        if pool.size < self.seed_size:
            return None
        group = nearest_neighbours(self._pts, idx, pool, self.seed_size + SEED_EXTRA)
        key = tuple(sorted(int(i) for i in group))
        if key in self._rejected:
            return None
        seeded = seed_fit(self._pts[group], self.kinds, self.sigma, self.seed_size - 1)
        if seeded is None:
            self._rejected.add(key)
            return None
        result, kept = seeded
        if tuple(sorted(int(i) for i in group[kept])) in self._dropped:
            self._rejected.add(key)
            return None
        rid = self._new_region(group[kept], result)
        self._update(rid)
        return rid if rid in self._regions else None

    def _refit(self, region: _Region) -> None:
        pts = self._pts[region.indices]
        n = len(region.indices)
        try:
            if n >= RESELECT_GROWTH * region.selected_at:
                region.selected_at = n
                chosen = simplest_explaining(
                    pts, self.kinds, self.sigma, max_release=MERGE_RELEASE,
                    initial={region.fit.kind: region.fit},
                )
                if chosen is None:
                    result = fit(pts, region.fit.kind, sigma=self.sigma, initial=region.fit)
                else:
                    result, kept = chosen
                    if kept.size < n:  # release the points the simpler kind does not explain
                        idx = np.asarray(region.indices)
                        self._assign[np.setdiff1d(idx, idx[kept])] = -1
                        region.indices = [int(i) for i in idx[kept]]
            else:
                result = fit(pts, region.fit.kind, sigma=self.sigma, initial=region.fit)
        except TactileOptError as exc:
            _log.debug("refit of primitive %d failed: %s", region.id, exc)
            return
        if result.kind != region.fit.kind:
            region.history.append(f"{region.fit.kind}->{result.kind}@{n}")
        region.fit = result
        region.version += 1

    def _release(self, region: _Region) -> bool:
        res = np.abs(region.fit.primitive.signed_distance(self._pts[region.indices]))
        bad = res > RELEASE_FACTOR * self.gate * self.sigma
        if not bad.any():
            return False
        idx = np.asarray(region.indices)
        self._assign[idx[bad]] = -1
        region.indices = [int(i) for i in idx[~bad]]
        return True

    def _absorb(self, region: _Region) -> bool:
        pool = self._unexplained()
        if pool.size == 0:
            return False
        ok, _ = self._gated(region, self._pts[pool], self.reach)
        if not ok.any():
            return False
        take = pool[ok]
        self._assign[take] = region.id
        region.indices.extend(int(i) for i in take)
        return True

    def _dissolve(self, region: _Region) -> None:
        self._assign[np.asarray(region.indices, dtype=np.int64)] = -1
        del self._regions[region.id]

    def _update(self, rid: int) -> None:
        """Refit, release, absorb until stable; then merge around ``rid``."""
        region = self._regions[rid]
        for _ in range(8):
            self._refit(region)
            released = self._release(region)
            if len(region.indices) <= kind_spec(region.fit.kind).dof:
                self._dissolve(region)
                return
            absorbed = self._absorb(region)
            if not (released or absorbed):
                break
        self._merge_around(rid)

    def _merge_candidates(self, a: _Region, b: _Region) -> bool:
        if a.fit.kind == b.fit.kind and a.fit.kind != "plane":
            da, db = a.fit.primitive.dimensions(), b.fit.primitive.dimensions()
            sa, sb = a.fit.std, b.fit.std
            if all(
                abs(da[k] - db[k]) <= 3.0 * (np.hypot(sa[k], sb[k]) + self.sigma) for k in da
            ):
                return True  # same kind and size: worth a union fit even if far apart
        pa, pb = self._pts[a.indices], self._pts[b.indices]
        lim = self.gate * self.sigma
        fa = np.mean(np.abs(a.fit.primitive.signed_distance(pb)) <= lim)
        fb = np.mean(np.abs(b.fit.primitive.signed_distance(pa)) <= lim)
        return bool(max(fa, fb) >= 0.5)

    def _try_merge(self, a: _Region, b: _Region) -> tuple[FitResult, list[int]] | None:
        """The union fit of two regions (and the points it keeps) if one surface explains
        them, allowing up to ``MERGE_RELEASE`` of the points to be released."""
        idx = np.asarray(a.indices + b.indices)
        lim = self.gate * self.sigma
        best: tuple[FitResult, list[int]] | None = None
        least = int(np.ceil((1.0 - MERGE_RELEASE) * idx.size))
        for start in (a.fit, b.fit):
            keep = idx
            try:
                res = fit(self._pts[keep], start.kind, sigma=self.sigma, initial=start)
                out = np.abs(res.residuals) > lim
                if out.any() and out.mean() <= MERGE_RELEASE:
                    keep = keep[~out]
                    res = fit(self._pts[keep], start.kind, sigma=self.sigma, initial=res)
                if not consistent(res, self.sigma, keep.size - res.dof):
                    # a touch of another wall pulls the union fit: let the majority win
                    robust = _robust_inliers(self._pts[idx], start.kind, self.sigma, res,
                                             res.dof + 1, least)
                    if robust is not None:
                        res, keep = robust[0], idx[robust[1]]
            except TactileOptError:
                continue
            if not consistent(res, self.sigma, keep.size - res.dof):
                continue
            if keep.size < (1.0 - MERGE_RELEASE) * idx.size:
                continue
            if a.fit.kind != b.fit.kind and not self._union_wins(a, b, res, idx.size - keep.size):
                continue
            if best is None or (keep.size, -bic(res, self.sigma)) > (
                len(best[1]), -bic(best[0], self.sigma)
            ):
                best = (res, [int(i) for i in keep])
        return best

    def _union_wins(self, a: _Region, b: _Region, res: FitResult, released: int) -> bool:
        """BIC of the union fit (a released point costs ``gate²``) against the two regions'
        fits: two kinds near a tangency each explain the other's points within the noise, so
        the χ² test alone would merge a sphere cap back into its cylinder."""
        s2 = self.sigma**2
        n = len(a.indices) + len(b.indices)
        union = res.cost / s2 + released * self.gate**2 + res.dof * np.log(n)
        apart = (a.fit.cost + b.fit.cost) / s2 + (a.fit.dof + b.fit.dof) * np.log(n)
        return bool(union <= apart)

    def _apply_merge(self, a: _Region, b: _Region, res: FitResult, kept: list[int]) -> int:
        """Replace regions ``a`` and ``b`` by their union fit (the older id is kept)."""
        keep, drop = (a, b) if a.id < b.id else (b, a)
        self._assign[np.asarray(keep.indices + drop.indices)] = -1
        keep.indices = kept
        keep.fit = res
        keep.selected_at = max(keep.selected_at, drop.selected_at)
        keep.version += 1
        keep.history.append(f"merged {drop.id}")
        self._assign[np.asarray(kept)] = keep.id
        del self._regions[drop.id]
        return keep.id

    def _merge_around(self, rid: int) -> None:
        merged = True
        while merged and rid in self._regions:
            merged = False
            a = self._regions[rid]
            for oid in sorted(self._regions):
                if oid == rid:
                    continue
                b = self._regions[oid]
                if not self._merge_candidates(a, b):
                    continue
                merged_fit = self._try_merge(a, b)
                if merged_fit is None:
                    continue
                rid = self._apply_merge(a, b, *merged_fit)
                merged = True
                break

    # -- internals: consolidation --------------------------------------------------------------
    def _consolidate(self, full: bool = False) -> bool:
        """Global pass: give points to the primitive that explains them best, merge every pair
        one surface explains, hand over the regions other primitives explain, simplify, and
        re-seed from the unexplained points; until nothing changes.

        ``full`` re-seeds around every unexplained point (the batch :func:`segment`); otherwise
        only around the points this pass released (the incremental map: ``add`` already tried
        a seed around its own point).
        """
        changed_any = False
        for _ in range(4):
            before = set(self._unexplained().tolist())
            changed = self._reassign()
            changed = self._tangent_sides() or changed
            changed = self._merge_all() or changed
            changed = self._hand_over() or changed
            changed = self._simplify() or changed
            changed = self._rechoose_duplicates() or changed
            around = None if full else set(self._unexplained().tolist()) - before
            changed = self._reseed(around) or changed
            changed = self._consensus_seeds(full) or changed
            changed = self._drop_unsupported() or changed
            changed_any = changed_any or changed
            if not changed:
                break
        return changed_any

    def _consensus_seeds(self, full: bool) -> bool:
        """Seeds by sample consensus among the unexplained points
        (:func:`~tactile_opt.segmentation.sampling.sample_consensus`): the hypothesis that
        explains the most of them, if it explains at least ``seed_size`` and one kind explains
        its consensus set at the strict seed level, becomes a new primitive; repeated until
        none is found. This finds a sparse wall whose touches are never each other's nearest
        neighbours. The incremental map searches again only once the unexplained points have
        grown by ``CONSENSUS_GROWTH`` (``full``: always)."""
        from tactile_opt.segmentation.seeds import SEED_ALPHA, SEED_MAX_RESIDUAL

        created = False
        kinds = [k for k in self.kinds if kind_spec(k).dof <= MAX_DOF]
        need = self.seed_size - CONSENSUS_SHORT
        while True:
            pool = self._unexplained()
            if pool.size < need:
                break
            if not full and pool.size < CONSENSUS_GROWTH * self._consensus_at:
                break
            least = self.seed_size
            if not full and not self._established():
                least = max(least, int(np.ceil(CONSENSUS_MAJORITY * pool.size)))
            key = ("consensus", tuple(pool.tolist()))
            if key in self._tried:
                break
            self._tried.add(key)
            self._consensus_at = pool.size
            cand = self._assign[: self._n] < 0
            cons = sample_consensus(self._pts[: self._n], kinds, self.sigma, self._rng,
                                    gate=self.gate, min_inliers=least,
                                    candidates=cand, min_candidates=need,
                                    max_others=CONSENSUS_OTHERS)
            if cons is None:
                break
            take = cons.inliers
            chosen = simplest_explaining(
                self._pts[take], kinds, self.sigma, max_release=0.25, alpha=SEED_ALPHA,
                max_residual=SEED_MAX_RESIDUAL,
                initial={cons.kind: cons.primitive},  # type: ignore[dict-item]
            )
            if chosen is None or chosen[1].size < self.seed_size - 1:
                break
            result, kept = chosen
            take = take[kept]
            if tuple(sorted(int(i) for i in take)) in self._dropped:
                break
            donors = {int(r) for r in self._assign[take] if r >= 0}
            for rid in donors:
                region = self._regions[rid]
                drop = set(take.tolist())
                region.indices = [i for i in region.indices if i not in drop]
                region.version += 1
            self._assign[take] = -1
            nid = self._new_region(take, result)
            self._regions[nid].history.append(f"consensus@{take.size}")
            for rid in sorted(donors):  # first dissolve the donors too small to stand
                region = self._regions[rid]
                if len(region.indices) <= kind_spec(region.fit.kind).dof + 1:
                    self._dissolve(region)
            for rid in sorted(donors):
                if rid in self._regions:
                    self._update(rid)
            if nid in self._regions:
                self._update(nid)
            created = True
            self._consensus_at = 0
        return created

    def _established(self) -> bool:
        """Whether some primitive holds at least ``SMALL_REGION·seed_size`` points.

        Until then the incremental map accepts a consensus seed only when it explains at least
        ``CONSENSUS_MAJORITY`` of the unexplained touches (the largest wall of a sparse set).
        While no wall is established every touch is unexplained, and among 20 touches spread
        over three walls that meet (a bore, its cap, its top plate) a 5-parameter cylinder
        explains 8 touches of all three by chance; such a seed takes the body touches that
        follow and the map fragments.
        """
        least = SMALL_REGION * self.seed_size
        return any(len(r.indices) >= least for r in self._regions.values())

    def _merge_all(self) -> bool:
        """Try the union fit of every pair of the same kind (and of the pairs
        :meth:`_merge_candidates` proposes), not only pairs of compatible size."""
        changed = False
        merged = True
        while merged:
            merged = False
            ids = sorted(self._regions)
            for i, ia in enumerate(ids):
                for ib in ids[i + 1:]:
                    a, b = self._regions[ia], self._regions[ib]
                    key = (ia, a.version, len(a.indices), ib, b.version, len(b.indices))
                    if key in self._tried:
                        continue
                    if a.fit.kind != b.fit.kind and not self._merge_candidates(a, b):
                        continue
                    merged_fit = self._try_merge(a, b)
                    if merged_fit is None:
                        self._tried.add(key)
                        continue
                    rid = self._apply_merge(a, b, *merged_fit)
                    self._update(rid)
                    merged = changed = True
                    break
                if merged:
                    break
        return changed

    def _reassign(self) -> bool:
        """Give every supporting point to the primitive that explains it best.

        A point moves when another primitive explains it (the gate of ``add``) with a
        normalised distance ``|d|/√(σ² + s²)`` smaller by ``REASSIGN_MARGIN`` than its own
        primitive's. A region that lost points is refitted with a fresh model choice (a seed
        that took a point of the neighbouring wall may have needed a wrong kind to fit it).
        """
        if len(self._regions) < 2:
            return False
        idx = np.flatnonzero(self._assign[: self._n] >= 0)
        pts = self._pts[idx]
        reach = self.reach
        ids = sorted(self._regions)
        z = np.full((len(ids), idx.size), np.inf)
        for j, rid in enumerate(ids):
            region = self._regions[rid]
            ok, _ = self._gated(region, pts, reach)
            own = self._assign[idx] == rid
            look = ok | own
            if not look.any():
                continue
            d = np.abs(region.fit.primitive.signed_distance(pts[look]))
            s = np.minimum(_prediction_std(region.fit, pts[look]), PREDICTION_CAP * self.sigma)
            z[j, look] = d / np.sqrt(self.sigma**2 + s * s)
        pos = {rid: j for j, rid in enumerate(ids)}
        cur = np.array([pos[int(r)] for r in self._assign[idx]])
        best = np.argmin(z, axis=0)
        cols = np.arange(idx.size)
        move = (best != cur) & (z[best, cols] + REASSIGN_MARGIN < z[cur, cols])
        for c, sph in self._tangent_pairs():  # the side of the tangency decides (see there)
            pair = {pos[c.id], pos[sph.id]}
            move &= ~(np.isin(cur, list(pair)) & np.isin(best, list(pair)))
        if not move.any():
            return False
        losers = {ids[j] for j in cur[move]}
        for k in np.flatnonzero(move):
            i, src, dst = int(idx[k]), ids[cur[k]], ids[best[k]]
            self._regions[src].indices.remove(i)
            self._regions[dst].indices.append(i)
            self._assign[i] = dst
        for rid in {ids[j] for j in best[move]} | losers:
            region = self._regions.get(rid)
            if region is None:
                continue
            if rid in losers:
                region.selected_at = 0  # a fresh model choice
            if len(region.indices) <= kind_spec(region.fit.kind).dof + 1:
                self._dissolve(region)
                continue
            region.version += 1
            self._update(rid)
        return True

    def _tangent_pairs(self) -> list[tuple[_Region, _Region]]:
        """(cylinder, sphere) region pairs that look tangent: radii within ``TANGENT_SLACK``
        of the cylinder's and the sphere centre within ``TANGENT_SLACK·R`` of its axis."""
        cyls = [r for r in self._regions.values() if r.fit.kind == "cylinder"]
        sphs = [r for r in self._regions.values() if r.fit.kind == "sphere"]
        out = []
        for c in cyls:
            cyl = c.fit.primitive
            for s in sphs:
                sph = s.fit.primitive
                q = sph.center - cyl.point
                off = float(np.linalg.norm(q - (q @ cyl.axis) * cyl.axis))
                if abs(sph.radius - cyl.radius) <= TANGENT_SLACK * cyl.radius and (
                    off <= TANGENT_SLACK * cyl.radius
                ):
                    out.append((c, s))
        return out

    def _tangent_sides(self) -> bool:
        """Tangent sphere and cylinder: each point goes to the side of the tangency circle it
        lies on, or a sphere is split off the end of a cylinder that swallowed it.

        Near the circle both surfaces explain a touch within the gate; which one it belongs to
        is decided by its axial side (the cylinder's side is where most of its support is):
        a sphere point on the cylinder's side that the cylinder explains moves to it, and
        conversely. A cylinder with no tangent sphere is tested for a tangent-sphere end
        (:func:`~tactile_opt.segmentation.tangency.tangent_split`) on the points no other
        primitive explains; a split that a free sphere fit confirms (χ² test, radius within
        ``TANGENT_SLACK``) becomes a new sphere region.
        """
        if "sphere" not in self.kinds:
            return False
        changed = False
        reach = self.reach
        paired: set[int] = set()
        for c, s in self._tangent_pairs():
            if c.id not in self._regions or s.id not in self._regions:
                continue
            paired.add(c.id)
            cyl = c.fit.primitive
            center = s.fit.primitive.center
            cside = np.sign(np.median(axial_side(self._pts[c.indices], cyl, center))) or 1.0
            moves = []
            for src, dst, want in ((s, c, 1.0), (c, s, -1.0)):
                idx = np.asarray(src.indices)
                t = cside * axial_side(self._pts[idx], cyl, center)
                wrong = want * t > 0
                if wrong.any():
                    ok, _ = self._gated(dst, self._pts[idx[wrong]], reach)
                    moves.append((src, dst, idx[wrong][ok]))
            moved = [m for m in moves if m[2].size]
            if not moved:
                continue
            for src, dst, take in moved:
                drop = set(take.tolist())
                src.indices = [i for i in src.indices if i not in drop]
                dst.indices.extend(int(i) for i in take)
                self._assign[take] = dst.id
            for r in (c, s):
                r.version += 1
            for r in (c, s):
                if r.id not in self._regions:
                    continue
                if len(r.indices) <= kind_spec(r.fit.kind).dof + 1:
                    self._dissolve(r)
                else:
                    self._update(r.id)
            changed = True
        for rid in sorted(self._regions):
            c = self._regions.get(rid)
            if c is None or c.fit.kind != "cylinder" or rid in paired:
                continue
            if len(c.indices) < 2 * self.seed_size:
                continue
            key = ("split", rid, c.version, len(c.indices))
            if key in self._tried:
                continue
            self._tried.add(key)
            idx = np.asarray(c.indices)
            pts = self._pts[idx]
            free = np.ones(idx.size, dtype=bool)
            for q in self._regions.values():
                if q.id != rid:
                    free &= ~self._gated(q, pts, reach)[0]
            def refit(stay: np.ndarray, c: _Region = c, pts: FloatArray = pts) -> Cylinder:
                try:
                    return fit(pts[stay], "cylinder", sigma=self.sigma,
                               initial=c.fit).primitive  # type: ignore[return-value]
                except TactileOptError:
                    return c.fit.primitive  # type: ignore[return-value]

            pool = self._unexplained()
            split = tangent_split(pts, c.fit.primitive, self.sigma, refit=refit,
                                  extra=self._pts[pool], candidates=free,
                                  min_points=self.seed_size - 2, gate=self.gate)
            if split is None:
                continue
            take = np.concatenate([idx[split.beyond], pool[split.extra]])
            try:
                res = fit(self._pts[take], "sphere", sigma=self.sigma, initial=split.sphere)
            except TactileOptError:
                continue
            r_cyl = c.fit.primitive.radius
            if not consistent(res, self.sigma, take.size - res.dof) or (
                abs(res.primitive.radius - r_cyl) > TANGENT_SLACK * r_cyl
            ):
                continue
            drop = set(take.tolist())
            c.indices = [i for i in c.indices if i not in drop]
            c.version += 1
            c.history.append(f"split sphere@{take.size}")
            self._assign[take] = -1
            sid = self._new_region(take, res)
            self._regions[sid].history.append(f"split from {rid}")
            self._update(rid)
            if sid in self._regions:
                self._update(sid)
            changed = True
        return changed

    def _duplicates(self) -> list[tuple[_Region, _Region]]:
        """(smaller, larger) pairs of cylinder regions that are the same cylinder: radii within
        ``TANGENT_SLACK``, axes within ``DUPLICATE_ANGLE`` and each axis within
        ``TANGENT_SLACK·R`` of the other's points on it."""
        cyls = sorted((r for r in self._regions.values() if r.fit.kind == "cylinder"),
                      key=lambda r: len(r.indices))
        out = []
        for i, d in enumerate(cyls):
            a = d.fit.primitive
            for c in cyls[i + 1:]:
                b = c.fit.primitive
                q = a.point - b.point
                off = float(np.linalg.norm(q - (q @ b.axis) * b.axis))
                if (
                    abs(a.radius - b.radius) <= TANGENT_SLACK * b.radius
                    and abs(float(a.axis @ b.axis)) >= np.cos(DUPLICATE_ANGLE)
                    and off <= TANGENT_SLACK * b.radius
                ):
                    out.append((d, c))
                    break
        return out

    def _rechoose_duplicates(self) -> bool:
        """A cylinder region that duplicates a larger one (the same cylinder, see
        :meth:`_duplicates`) but did not merge with it, or a small one (fewer than
        ``SMALL_REGION·seed_size`` points) next to other primitives, may be a seed that took a
        touch or two of a neighbouring wall: five parameters bend a cylinder through a sphere
        cap's touches and a body touch. Its points are refitted with the simpler kinds
        by sample consensus (:func:`~tactile_opt.segmentation.sampling.sample_consensus`); a
        kind that explains ``seed_size − CONSENSUS_SHORT`` and three quarters of them at the
        seed level replaces the cylinder (Occam's rule), the rest are released."""
        from tactile_opt.segmentation.seeds import SEED_ALPHA, SEED_MAX_RESIDUAL

        changed = False
        others = [k for k in self.kinds if k != "cylinder" and kind_spec(k).dof <= MAX_DOF]
        small = [r for r in self._regions.values()
                 if r.fit.kind == "cylinder" and len(r.indices) < SMALL_REGION * self.seed_size]
        suspects = {d.id: d for d, _ in self._duplicates()}
        if len(self._regions) > 1:
            suspects.update((r.id, r) for r in small)
        for d in sorted(suspects.values(), key=lambda r: r.id):
            if d.id not in self._regions or not others:
                continue
            key = ("rechoose", d.id, d.version, len(d.indices))
            if key in self._tried:
                continue
            self._tried.add(key)
            idx = np.asarray(d.indices)
            least = max(self.seed_size - CONSENSUS_SHORT, int(np.ceil(0.75 * idx.size)))
            # sample consensus on the region's own points: a fit of all of them is pulled by
            # the neighbouring wall's touch, so dropping the worst point drops a good one
            cons = sample_consensus(self._pts[idx], others, self.sigma, self._rng,
                                    gate=self.gate, min_inliers=least)
            if cons is None:
                continue
            chosen = simplest_explaining(
                self._pts[idx[cons.inliers]], [cons.kind], self.sigma, max_release=0.0,
                alpha=SEED_ALPHA, max_residual=SEED_MAX_RESIDUAL,
                initial={cons.kind: cons.primitive},  # type: ignore[dict-item]
            )
            if chosen is None or chosen[1].size < least:
                continue
            result, kept = chosen
            kept = cons.inliers[kept]
            d.history.append(f"cylinder->{result.kind}@{kept.size} (duplicate)")
            self._assign[np.setdiff1d(idx, idx[kept])] = -1
            d.fit, d.indices = result, [int(i) for i in idx[kept]]
            d.selected_at = kept.size
            d.version += 1
            self._update(d.id)
            changed = True
        return changed

    def _drop_unsupported(self) -> bool:
        """Dissolve a small cylinder whose own touches could not seed a primitive.

        A cylinder region of fewer than ``SMALL_CYLINDER`` points has at most 6 residual
        degrees of freedom: five parameters bend it through a few touches of each of two or
        three walls and the χ² test passes. Its *own* points are those farther than the widest
        gate of ``add`` (``gate·σ·√(1 + PREDICTION_CAP²)``) from every other primitive's surface
        (no proximity test: the question is whether other surfaces explain them); when fewer
        than ``seed_size − CONSENSUS_SHORT`` of them remain (the least a consensus seed starts
        from), the region rests on touches that other primitives explain, and it is dissolved:
        the other primitives take back their touches, the rest wait unexplained (a wall of
        fewer touches than a seed is not required). A seed of exactly the dropped points is
        not formed again.
        """
        if len(self._regions) < 2:
            return False
        changed = False
        lim = self.gate * self.sigma * np.hypot(1.0, PREDICTION_CAP)
        need = self.seed_size - CONSENSUS_SHORT
        for rid in sorted(self._regions, key=lambda r: len(self._regions[r].indices)):
            region = self._regions.get(rid)
            if region is None or region.fit.kind != "cylinder" or len(self._regions) < 2:
                continue
            if len(region.indices) >= SMALL_CYLINDER:
                continue
            pts = self._pts[region.indices]
            shared = np.zeros(len(region.indices), dtype=bool)
            for q in self._regions.values():
                if q.id != rid:
                    shared |= np.abs(q.fit.primitive.signed_distance(pts)) <= lim
            if np.count_nonzero(~shared) >= need:
                continue
            _log.debug("dropping cylinder %d (%d points, %d own)", rid, len(region.indices),
                       int(np.count_nonzero(~shared)))
            self._dropped.add(tuple(sorted(region.indices)))
            self._dissolve(region)
            for q in list(self._regions.values()):
                if q.id in self._regions and self._absorb(q):
                    self._update(q.id)
            changed = True
        return changed

    def _simplify(self) -> bool:
        """Occam's rule on each region's own points.

        The points of a region that another primitive also explains are *shared*; if a kind
        with fewer parameters explains the rest (at the strict seed level), the region becomes
        that kind on the rest and the shared points go to the other primitives. A seed that
        took one touch of the neighbouring wall needs a bent surface (a tilted cylinder through
        a sphere cap) to fit it; without that touch the simpler true kind fits.
        """
        from tactile_opt.segmentation.seeds import SEED_ALPHA

        changed = False
        reach = self.reach
        tangent = {s.id for _, s in self._tangent_pairs()}
        for rid in sorted(self._regions):
            region = self._regions.get(rid)
            if region is None or len(self._regions) < 2 or rid in tangent:
                continue
            dof = kind_spec(region.fit.kind).dof
            simpler = [k for k in self.kinds if kind_spec(k).dof < dof]
            if not simpler:
                continue
            idx = np.asarray(region.indices)
            shared = np.zeros(idx.size, dtype=bool)
            for q in self._regions.values():
                if q.id != rid:
                    shared |= self._gated(q, self._pts[idx], reach)[0]
            if not shared.any() or shared.all():
                continue
            own = idx[~shared]
            key = ("simplify", tuple(own.tolist()))
            if key in self._tried:
                continue
            chosen = simplest_explaining(
                self._pts[own], simpler, self.sigma, max_release=0.0, alpha=SEED_ALPHA
            )
            if chosen is None:
                self._tried.add(key)
                continue
            result, _ = chosen
            region.history.append(f"{region.fit.kind}->{result.kind}@{own.size} (simplified)")
            region.fit, region.indices = result, [int(i) for i in own]
            region.selected_at = own.size
            region.version += 1
            self._assign[idx[shared]] = -1
            self._update(rid)
            for q in list(self._regions.values()):
                if q.id != rid and q.id in self._regions:
                    if self._absorb(q):
                        self._update(q.id)
            changed = True
        return changed

    def _hand_over(self) -> bool:
        """Dissolve a region whose points the other primitives explain.

        Regions are visited smallest first. A region is dissolved when at least as many of its
        points are explained by other primitives (the gate of ``add``) as are not, the rest
        cannot form a seed, and every receiving primitive stays consistent with the noise
        (χ² test) once refitted with the points it receives. This removes a seed that mixed
        two walls: each wall's primitive takes back its own points.
        """
        changed = False
        reach = self.reach
        tangent = {s.id for _, s in self._tangent_pairs()}
        for rid in sorted(self._regions, key=lambda r: len(self._regions[r].indices)):
            region = self._regions.get(rid)
            if region is None or len(self._regions) < 2 or rid in tangent:
                continue
            idx = np.asarray(region.indices)
            pts = self._pts[idx]
            others = [q for q in self._regions.values() if q.id != rid]
            z = np.full((len(others), idx.size), np.inf)
            for j, q in enumerate(others):
                ok, _ = self._gated(q, pts, reach)
                dq = np.abs(q.fit.primitive.signed_distance(pts))
                z[j, ok] = dq[ok]
            best = np.argmin(z, axis=0)
            explained = np.isfinite(z[best, np.arange(idx.size)])
            rest = int(np.count_nonzero(~explained))
            if rest >= self.seed_size or explained.sum() < rest:
                continue
            refits: dict[int, tuple[FitResult, list[int]]] = {}
            for j, q in enumerate(others):
                take = idx[explained & (best == j)]
                if take.size == 0:
                    continue
                union = np.concatenate([np.asarray(q.indices), take])
                try:
                    res = fit(self._pts[union], q.fit.kind, sigma=self.sigma, initial=q.fit)
                except TactileOptError:
                    break
                if not consistent(res, self.sigma, union.size - res.dof):
                    break
                refits[q.id] = (res, [int(i) for i in union])
            else:
                self._dissolve(region)
                for qid, (res, union) in refits.items():
                    q = self._regions[qid]
                    q.fit, q.indices = res, union
                    q.version += 1
                    q.history.append(f"took {rid}")
                    self._assign[np.asarray(union)] = qid
                for qid in refits:
                    if qid in self._regions:
                        self._update(qid)
                changed = True
        return changed

    def _reseed(self, around: set[int] | None = None) -> bool:
        """Try a seed around every unexplained point (or only those in ``around``), the most
        compact neighbourhoods first (a group already rejected is not fitted again)."""
        pool = self._unexplained()
        if pool.size < self.seed_size or (around is not None and not around):
            return False
        pts = self._pts[pool]
        dist = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
        radius = np.sort(dist, axis=1)[:, self.seed_size - 1]
        created = False
        for i in pool[np.argsort(radius, kind="stable")]:
            if around is not None and int(i) not in around:
                continue
            if self._assign[i] < 0 and self._seed_around(int(i)) is not None:
                created = True
        return created

    # -- internals: snapshots and relations ----------------------------------------------------
    def _mapped_base(self, region: _Region) -> MappedPrimitive:
        cached = self._mapped.get(region.id)
        if cached is not None and cached[0] == region.version and len(
            cached[1].indices
        ) == len(region.indices):
            return cached[1]
        f = region.fit
        pts = self._pts[region.indices]
        res = f.primitive.signed_distance(pts)
        mp = MappedPrimitive(
            id=region.id,
            kind=f.kind,
            primitive=f.primitive,
            covariance=f.covariance,
            std=f.std,
            indices=np.sort(np.asarray(region.indices, dtype=np.int64)),
            rms=float(np.sqrt(np.mean(res * res))),
            fit=f,
        )
        self._mapped[region.id] = (region.version, mp)
        return mp

    def _with_relations(self, base: dict[int, MappedPrimitive]) -> dict[int, MappedPrimitive]:
        out = dict(base)
        used: set[int] = set()
        for rel in RELATIONS:
            for ia, a in base.items():
                for ib, b in base.items():
                    if ia == ib or ia in used or ib in used:
                        continue
                    if (a.kind, b.kind) != rel.kinds:
                        continue
                    if rel.kinds[0] == rel.kinds[1] and ia > ib:
                        continue
                    assert isinstance(a.fit, FitResult) and isinstance(b.fit, FitResult)
                    key = (rel.name, ia, self._regions[ia].version, len(a.indices),
                           ib, self._regions[ib].version, len(b.indices))
                    if key not in self._joint:
                        self._joint[key] = detect_relation(
                            rel, a.fit, b.fit, self._pts[a.indices], self._pts[b.indices],
                            self.sigma,
                        )
                    joint = self._joint[key]
                    if joint is None:
                        continue
                    used.update((ia, ib))
                    for j, (mp, partner) in enumerate(((a, ib), (b, ia))):
                        cov = joint.covariances[j]
                        out[mp.id] = MappedPrimitive(
                            id=mp.id,
                            kind=mp.kind,
                            primitive=joint.primitives[j],
                            covariance=cov,
                            std=dimension_std(mp.kind, cov),
                            indices=mp.indices,
                            rms=float(np.sqrt(np.mean(joint.residuals[j] ** 2))),
                            fit=joint,
                            relations=(f"{rel.name}:{partner}",),
                        )
        return out
