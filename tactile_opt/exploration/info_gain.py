r"""Information-driven touch selection (registry name ``info-gain``; numpy + the Best Cone program).

Every path is chosen by maximising, over a finite set of candidate paths ``c``,

.. math::

    J(c) = \frac{I(c) + λ\, E(c)}{ℓ(c) + ℓ_0}

* ``I(c)`` — the expected information of the predicted contact ``x_c``: the D-optimal
  (default) or A-optimal gain of :func:`~tactile_opt.exploration.information.information_gain`
  from the covariance of the map primitive the path is predicted to touch and the Jacobian of
  the geometric distance at ``x_c``; 0 when that primitive is already identified (under the
  run's rule) or nothing is predicted.
* ``E(c)`` — the exploration term: ``ν(x_c) · α(c)/π`` with ``α`` the empty-cone angle of the
  path's direction (the Best Cone objective, :func:`~.information.empty_cone_angles`) and the
  novelty ``ν = min(1, dist(x_c, touches)/coverage)^p`` (``p = novelty_power``, default 3:
  a contact a few centimetres from the last touches is worth almost nothing, so the tip goes
  to wall it has not touched instead of creeping along a known one). When the map predicts no
  contact (an unexplained direction) the line travels ``L = min(room, max_unknown)`` and
  ``ν = u(c)/max_unknown`` with ``u`` the part of the line farther than ``free_coverage``
  from the path the tip has travelled (:meth:`InfoGainSearch.unverified_length`): such a line
  is worth the free space it verifies, not the room — a line through space already travelled,
  or into a corner of the workspace, only repeats a look (``verify_free=False``: ``u = L``).
* ``ℓ(c)`` — the expected path length [m]: to the predicted contact, or ``L`` when the map
  predicts none; ``ℓ_0`` [m] prices a touch itself, so the ratio trades touches against
  metres.

Predicted contacts come only from the map: rays are cast against the map's current primitives
(:func:`~.information.first_exits`), never against the environment. A primitive is an infinite
surface but a wall is not, so the prediction is trimmed by what the run has seen:

* *free sides* come from the touches (the side each supporting touch was approached from);
* *unions* (:meth:`InfoGainSearch.unions`): two primitives each of whose touches lie well
  inside the other's rock side are bores that meet — the free space is their union, and
  neither is predicted inside the other's free side (the lateral bore's cylinder where it
  passes through the main bore, the main bore's where the lateral leaves it);
* *misses* (:meth:`InfoGainSearch.holes`): a line aimed at a primitive's predicted contact
  that touched nothing, or touched off that primitive's surface, leaves a hole of radius
  ``miss_radius`` there, so a wrong prediction (a plane fitted to a curved patch) is not
  chased twice.

Candidates: lines from the tip along ``n_directions`` near-uniform directions (a Fibonacci
sphere, randomly rotated at every step), the Best Cone axis, and the next step of the USD
lattice on the current surface. Directions that leave the workspace within ``min_travel`` or
point into the wall just touched (more than ``allowed_half_angle`` from its free-side normal)
are dropped; after a path that met a wall within ``min_travel`` (a wall the map did not
predict there, or predicted wrongly), also every direction into the half-space of that
approach, so the tip backs off instead of bumping the same spot again. The maximisation is
exhaustive over the candidates (they are few and the objective is cheap).

While a lattice grows from a touch no map surface passes near (no primitive yet: the map
predicts nothing there), the USD lattice grows on that surface until the map seeds a
primitive, as in Best Cone; a lattice touch on a wall the map already knows (the body
cylinder next to the plate being seeded) is not taken as a vertex (``lattice_on_unknown``), so
the lattice grows on the unknown wall only. When no lattice is active, the latest unexplained
touch off every map surface (a wall seen once, e.g. the lateral bore grazed early while the
main bore was still unmapped) seeds a new lattice; each touch seeds at most one.

With ``coverage_mode``, once every mapped wall is identified (or given up) and no lattice
grows, the objective has no information term left to weigh; the tip then goes straight to the
nearest place the completeness test below flags (:meth:`InfoGainSearch.uncovered`,
:meth:`InfoGainSearch.unexplored`), along an allowed direction.

Truth-free completeness (:meth:`InfoGainSearch.complete`, used by the loop's
``stop="confidence"`` together with the map's simultaneous 95 % confidence of
:func:`~tactile_opt.segmentation.truth_free_status`). From up to 24 of the places the tip has
been, 48 fixed rays are cast against the map (free sides taken from the touches' approach
directions, and the unions of the scoring, not its misses: see ``complete_trims``); the map
is complete when

1. no unexplained touch lies off every map surface (a wall seen but not mapped);
2. every contact the map predicts along the rays lies within ``coverage`` of a touch
   (:meth:`uncovered`: no known wall left untouched); on a sphere, within
   ``min(coverage, sphere_coverage · radius)``. A sphere is the one primitive closed in every
   direction: from inside it every ray meets it, so (3) below never sees past it, and with
   the plain ``coverage`` (0.25 m) one touch would cover a whole 0.115 m cap — the generic
   shape's cap alone, ten touches into a run, passed as a finished ball-shaped cavity.
   A bore is open along its axis, where (3) looks. A sphere the map has fitted tangent to a
   cylinder is a cap closing that bore (:meth:`caps`): its hemisphere inside the bore is no
   wall, and is not asked to be touched;
3. along every ray on which the map predicts *no* contact (rays into the rock of the wall the
   tip rests on excluded), the point ``min(room, max_unknown)`` ahead lies within
   ``free_coverage`` of the path the tip has travelled (:meth:`unexplored`: the map claims
   free space only where the tip has verified it). This catches the wall that is missing
   altogether — the plate closing the generic shape's cylinder, a cap the cylinder fit
   absorbed — which (1) and (2) cannot see.

Only the map, the touches and the tip's own path are used: a robot can evaluate it.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.best_cone import AllowedCone, BestConeSolver
from tactile_opt.exploration.info_gain_options import InfoGainOptions
from tactile_opt.exploration.information import (
    distance_gradients,
    empty_cone_angles,
    first_exits,
    information_gain,
)
from tactile_opt.exploration.motions import Line, Motion, MoveTo
from tactile_opt.exploration.phased import current_primitive
from tactile_opt.exploration.strategy import Outcome, Strategy, View, free_side_normal
from tactile_opt.exploration.usd import UsdLattice
from tactile_opt.segmentation.relations import related_by

__all__ = ["InfoGainSearch", "fibonacci_directions"]

#: Rays per visited position of the completeness check, and positions it samples.
_COMPLETE_RAYS = 48
_COMPLETE_POSITIONS = 24
#: Step back along a touch's approach to a point in free space [m].
_FREE_STEP = 0.01
#: Spacing of the samples kept of the travelled path [m].
_PATH_STEP = 0.02
#: Touches of each primitive in the other's rock side that join two primitives by a union.
_UNION_SUPPORT = 3
#: ... and at least this fraction of its touches.
_UNION_FRACTION = 0.25
#: Samples along a line at which :meth:`InfoGainSearch.unverified_length` checks the path.
_FREE_SAMPLES = 25


def _resample(path: FloatArray, step: float) -> FloatArray:
    """Points every ``step`` [m] along a polyline (K, 3), its vertices included, shape (N, 3)."""
    path = path.reshape(-1, 3)
    out = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = int(np.ceil(np.linalg.norm(b - a) / step))
        if n > 0:
            out.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.vstack(out)


def fibonacci_directions(m: int) -> FloatArray:
    """``m`` near-uniform unit vectors on the sphere (the golden-angle spiral), shape (m, 3)."""
    i = np.arange(m) + 0.5
    z = 1.0 - 2.0 * i / m
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _random_rotation(rng: np.random.Generator) -> FloatArray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


class InfoGainSearch(Strategy):
    """Choose the path of most expected information per metre (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        The strategy's random stream.
    **options
        See :class:`~tactile_opt.exploration.info_gain_options.InfoGainOptions` (22 options,
        e.g. ``criterion``, ``weight`` ``λ`` [nat], ``touch_cost`` ``ℓ_0`` [m], ``coverage``
        [m], ``n_directions``, ``spacing`` [m], ``complete_trims``, ``arc_lead`` [rad]).
    """

    name = "info-gain"
    Options = InfoGainOptions
    criterion: str
    weight: float
    touch_cost: float
    coverage: float
    sphere_coverage: float
    max_unknown: float
    n_directions: int
    spacing: float
    max_usd_points: int
    allowed_half_angle: float
    min_travel: float
    min_separation: float
    novelty_power: float
    free_coverage: float
    touch_sides: bool
    verify_free: bool
    coverage_mode: bool
    miss_radius: float
    union_margin: float
    arc_lead: float
    lattice_on_unknown: bool
    complete_trims: str

    def __init__(self, *, rng: np.random.Generator, **options: Any) -> None:
        super().__init__(rng=rng, **options)
        self._holes: tuple[tuple, list[Any]] | None = None
        self._aim: tuple[int, FloatArray] | None = None
        self._missed: dict[int, list[FloatArray]] = {}
        self.solver = BestConeSolver()
        self.lattice: UsdLattice | None = None
        self.visited: list[FloatArray] = []
        self._last_touch: FloatArray | None = None
        self._last_free: FloatArray | None = None
        self._last_kind = "line"
        self._pending_lattice: UsdLattice | None = None
        self._free_at: dict[int, FloatArray] = {}
        self._travelled: list[FloatArray] = []
        self._reseeded: set[int] = set()
        self._tree: tuple[int, Any] | None = None
        self._bumped = False
        self.last_scores: dict[str, Any] = {}

    # -- the objective ---------------------------------------------------------------------------
    def free_sides(self, view: View, *, from_touches: bool = False) -> list[float]:
        """Sign of each map primitive's signed distance on its free side.

        Default: where the tip has been (the median over the visited positions). With
        ``from_touches``: where the primitive's supporting touches came from (the median sign
        ``_FREE_STEP`` back along each touch's approach, where the tip was in free space),
        falling back to the visited positions for a primitive without such touches. -1 when
        there is nothing to go by.

        Scoring and the completeness test use the touch rule: the visited positions put the
        lateral bore's free side *outside* it (the tip is mostly in the main bore, outside the
        lateral's cylinder), so rays entering its cylinder were predicted to touch it; with the
        touch rule the lateral's infinite surface where it passes through the main bore's free
        space is removed by the union of the two (:meth:`unions`).
        """
        pts = view.map.points
        pos = np.asarray([*self.visited, view.position]).reshape(-1, 3)
        out = []
        for mp in view.map.primitives:
            idx = [int(i) for i in mp.indices if int(i) in self._free_at] if from_touches else []
            if idx:
                back = pts[idx] + _FREE_STEP * np.asarray([self._free_at[i] for i in idx])
                s = float(np.median(np.sign(mp.primitive.signed_distance(back))))
            else:
                s = float(np.median(np.sign(mp.primitive.signed_distance(pos))))
            out.append(1.0 if s > 0 else -1.0)
        return out

    def score_lines(self, view: View, directions: FloatArray) -> dict[str, FloatArray]:
        """The objective's pieces for lines from the tip along ``directions`` (M, 3).

        Returns
        -------
        dict
            ``"t"`` predicted contact distance [m] (``inf``: none), ``"primitive"`` index into
            ``view.map.primitives`` (-1: none), ``"gain"`` ``I`` [nat or 1], ``"explore"``
            ``E`` [1], ``"cost"`` ``ℓ`` [m], ``"room"`` workspace exit distance [m],
            ``"score"`` ``J``.
        """
        p = np.asarray(view.position, dtype=float)
        d = np.atleast_2d(np.asarray(directions, dtype=float))
        room = view.workspace.exit_distance(np.broadcast_to(p, d.shape), d)
        prims = view.map.primitives
        sides = self.free_sides(view, from_touches=True)
        t, which = first_exits(
            [m.primitive for m in prims], sides, p, d, room,
            holes=self.holes(view), hole_radius=self.miss_radius,
            unions=self.unions(view, sides), union_margin=self.union_margin,
        )
        hit = which >= 0
        x = p + np.where(hit, t, 0.0)[:, None] * d
        gain = np.zeros(d.shape[0])
        for k, mp in enumerate(prims):
            sel = which == k
            if not np.any(sel) or not self.wanted(view, mp):
                continue
            g = distance_gradients(mp.primitive, x[sel])
            gain[sel] = information_gain(mp.covariance, g, view.map.sigma, self.criterion)
        touched = view.map.points
        explore = empty_cone_angles(p, d, touched) / np.pi
        if np.any(hit) and len(touched):
            near = np.min(np.linalg.norm(x[hit, None, :] - touched[None, :, :], axis=2), axis=1)
            nov = np.ones(d.shape[0])
            nov[hit] = np.minimum(1.0, near / self.coverage) ** self.novelty_power
            explore = explore * nov
            # a contact on top of an earlier touch only averages noise, and where the map's
            # kind is wrong it adds nothing at all: no gain closer than min_separation
            crowded = np.zeros(d.shape[0], dtype=bool)
            crowded[hit] = near < self.min_separation
            gain[crowded] = 0.0
        # a line the map cannot predict travels min(room, max_unknown); it is worth the free
        # space along it the tip has not verified yet (not the room: at the workspace boundary
        # or in a stretch already travelled it would only repeat a look)
        travel = np.minimum(room, self.max_unknown)
        if self.verify_free:
            fresh = self.unverified_length(p, d[~hit], travel[~hit])
        else:
            fresh = travel[~hit]
        explore[~hit] *= fresh / self.max_unknown
        cost = np.where(hit, t, travel)
        score = (gain + self.weight * explore) / (cost + self.touch_cost)
        return {
            "t": t,
            "primitive": which,
            "gain": gain,
            "explore": explore,
            "cost": cost,
            "room": room,
            "score": score,
        }

    def unverified_length(
        self, origin: FloatArray, directions: FloatArray, travel: FloatArray
    ) -> FloatArray:
        """Length of each segment ``origin + s·d``, ``0 <= s <= travel``, farther than
        ``free_coverage`` from the path the tip has travelled.

        Parameters
        ----------
        origin : (3,) ndarray
            Start of the segments [m].
        directions : (M, 3) ndarray
            Unit directions.
        travel : (M,) ndarray
            Segment lengths [m].

        Returns
        -------
        (M,) ndarray
            ``travel`` times the fraction of ``_FREE_SAMPLES`` evenly spaced midpoints that are
            unverified [m] (all of ``travel`` before the tip has moved).
        """
        d = np.atleast_2d(np.asarray(directions, dtype=float))
        travel = np.asarray(travel, dtype=float).reshape(-1)
        tree = self._travelled_tree()
        if tree is None or not d.shape[0]:
            return travel.copy()
        u = (np.arange(_FREE_SAMPLES) + 0.5) / _FREE_SAMPLES
        q = origin + (travel[:, None] * u[None, :])[:, :, None] * d[:, None, :]  # (M, S, 3)
        dist, _ = tree.query(q.reshape(-1, 3), distance_upper_bound=self.free_coverage)
        fresh = ~np.isfinite(dist).reshape(q.shape[:2])
        return travel * fresh.mean(axis=1)

    def _travelled_tree(self) -> Any:
        if not self._travelled:
            return None
        if self._tree is None or self._tree[0] != len(self._travelled):
            from scipy.spatial import cKDTree

            self._tree = (len(self._travelled), cKDTree(np.vstack(self._travelled)))
        return self._tree[1]

    def unions(self, view: View, sides: Sequence[float]) -> list[list[int]]:
        """Per map primitive, the primitives it is joined to by a union of free spaces.

        Primitives ``j`` and ``k`` are joined when at least ``_UNION_SUPPORT`` and
        ``_UNION_FRACTION`` of ``k``'s touches lie deeper than ``union_margin`` in ``j``'s
        rock side *and* as many of ``j``'s in ``k``'s, and the map has no tangency relation
        between them: each wall continues where the other is open, as two bores that
        meet (the lateral's touches lie outside the main bore's cylinder, the main bore's
        outside the lateral's). A wall that closes another (a plate across a cylinder, a cap
        at its end) has its touches on the other's free side, so it is never joined. Inside
        a joined primitive's free side no wall of the other is predicted
        (:func:`~.information.first_exits`).
        """
        prims = view.map.primitives
        out: list[list[int]] = [[] for _ in prims]
        if self.union_margin <= 0 or len(prims) < 2:
            return out
        pts = view.map.points
        deep = [
            [
                int(np.count_nonzero(
                    side * mp.primitive.signed_distance(pts[list(other.indices)])
                    < -self.union_margin
                ))
                for other in prims
            ]
            for mp, side in zip(prims, sides, strict=True)
        ]  # deep[j][k]: touches of k in j's rock side
        for j, k in itertools.combinations(range(len(prims)), 2):
            related = any("tangent" in name for name in related_by(prims[j], prims[k]))
            if related:  # a cap tangent to its cylinder meets it, it does not join it
                continue
            need_k = max(_UNION_SUPPORT, _UNION_FRACTION * prims[k].n_points)
            need_j = max(_UNION_SUPPORT, _UNION_FRACTION * prims[j].n_points)
            if deep[j][k] >= need_k and deep[k][j] >= need_j:
                out[j].append(k)
                out[k].append(j)
        return out

    def holes(self, view: View) -> list[Any]:
        """Per map primitive, a k-d tree of the contacts it predicted and missed, or None.

        A line aimed at a primitive's predicted contact that touched nothing, or touched off
        that primitive's surface, is a *miss* (:meth:`_judge_aim`): the wall the primitive
        models is not where it predicted (a plane fitted to a curved patch, a bore's surface
        where it is open to another). :func:`~.information.first_exits` then ignores that
        primitive's crossings within ``miss_radius`` of its misses, so the same wrong
        prediction is not chased again.
        """
        prims = view.map.primitives
        if not prims or not self._missed or self.miss_radius <= 0:
            return [None] * len(prims)
        key = tuple((m.id, len(self._missed.get(m.id, ()))) for m in prims)
        if self._holes is not None and self._holes[0] == key:
            return self._holes[1]
        from scipy.spatial import cKDTree

        out = [
            cKDTree(np.asarray(self._missed[m.id])) if self._missed.get(m.id) else None
            for m in prims
        ]
        self._holes = (key, out)
        return out

    def wanted(self, view: View, mp: Any) -> bool:
        """Whether touches on map primitive ``mp`` still carry information worth a path: it is
        not identified (under the run's rule) and fewer than ``max_usd_points`` touches have
        failed to identify it (beyond that its kind is likely wrong; it is given up, as Best
        Cone gives up a lattice)."""
        return mp.n_points < self.max_usd_points and not view.identified(mp.id)

    # -- choosing ----------------------------------------------------------------------------
    def _directions(self, view: View) -> FloatArray:
        d = fibonacci_directions(self.n_directions) @ _random_rotation(self.rng).T
        extra = []
        pts = view.map.points
        away = self._wall_normal(view)
        if len(pts):
            far = np.linalg.norm(pts - view.position, axis=1) > 1e-6
            allowed = None if away is None else AllowedCone(away, self.allowed_half_angle)
            if np.any(far):
                extra.append(self.solver.solve(view.position, pts[far], allowed=allowed).direction)
        if extra:
            d = np.vstack([np.asarray(extra), d])
        keep = np.ones(d.shape[0], dtype=bool)
        if away is not None:
            keep &= d @ away >= np.cos(self.allowed_half_angle)
        if self._bumped and self._last_free is not None:
            # the last path met a wall within min_travel where the map predicted none: the map
            # is wrong about it, so trust the measured approach instead and back off
            keep &= d @ self._last_free >= 0.0
        p = np.broadcast_to(view.position, d.shape)
        keep &= view.workspace.exit_distance(p, d) >= self.min_travel
        return d[keep] if np.any(keep) else d[:1]

    def _wall_normal(self, view: View) -> FloatArray | None:
        return free_side_normal(view, self._last_touch, self._last_free)

    def _lattice_candidate(self, view: View) -> tuple[list[Motion], UsdLattice] | None:
        lat = self.lattice
        if lat is None or lat.exhausted or lat.n_vertices >= self.max_usd_points:
            return None
        trial = copy.deepcopy(lat)
        path = trial.next_path()
        return None if path is None else (path, trial)

    def _reseed(self, view: View) -> tuple[list[Motion], UsdLattice] | None:
        """A new lattice on the latest unexplained touch that no primitive's surface passes
        near (a wall seen but not mapped yet), if one is left untried; each touch seeds at
        most one lattice."""
        pts = view.map.points
        for i in np.flatnonzero(np.asarray(view.map.assignment) < 0)[::-1]:
            i = int(i)
            if i in self._reseeded or i not in self._free_at or not self.off_map(view, pts[i]):
                continue
            self._reseeded.add(i)
            lat = self._new_lattice(pts[i], self._free_at[i])
            lat.set_seed_index(i)
            path = lat.next_path()
            if path is not None:
                return path, lat
        return None

    def _score_lattice(self, view: View, path: Sequence[Motion], lat: UsdLattice) -> float:
        pid = current_primitive(view, lat)
        if pid is None:
            return -np.inf
        mp = view.map.primitive(pid)
        if not self.wanted(view, mp):
            return -np.inf
        start = next((m.target for m in path if isinstance(m, MoveTo)), view.position)
        x = mp.primitive.project(np.asarray(start)[None, :])
        g = distance_gradients(mp.primitive, x)
        gain = float(information_gain(mp.covariance, g, view.map.sigma, self.criterion)[0])
        cost = float(np.linalg.norm(np.asarray(start) - view.position)) + self.spacing
        return gain / (cost + self.touch_cost)

    def next_path(self, view: View) -> Sequence[Motion]:
        self._pending_lattice = None
        self._aim = None
        if view.map.n_points == 0:
            self._last_kind = "line"
            return [Line(self.random_direction(view=view))]
        lattice = self._lattice_candidate(view)
        if lattice is None:
            lattice = self._reseed(view) or lattice
        if lattice is not None and self.off_map(view, lattice[1].points[0]):
            # seed phase: the map knows nothing where the lattice grows
            return self._take_lattice(*lattice)
        if self.coverage_mode and lattice is None:
            line = self._coverage_line(view)
            if line is not None:
                self._last_kind = "line"
                return [line]
        d = self._directions(view)
        s = self.score_lines(view, d)
        i = int(np.argmax(s["score"]))
        best = float(s["score"][i])
        self.last_scores = {k: v[i] for k, v in s.items()}
        if lattice is not None and self._score_lattice(view, *lattice) > best:
            return self._take_lattice(*lattice)
        self._last_kind = "line"
        if s["room"][i] < self.min_travel:  # boxed in at the workspace boundary
            return [Line(self.random_direction(self._wall_normal(view), view=view))]
        travel = None if s["primitive"][i] >= 0 else self.max_unknown
        if travel is not None and travel >= s["room"][i]:
            travel = None
        k = int(s["primitive"][i])
        if k >= 0 and self.miss_radius > 0:
            mp = view.map.primitives[k]
            self._aim = (mp.id, np.asarray(view.position) + float(s["t"][i]) * d[i])
        return [Line(d[i], max_travel=travel)]

    def _coverage_line(self, view: View) -> Line | None:
        """With every mapped wall identified (or given up), a line to the nearest place the
        completeness test flags (:meth:`uncovered`, :meth:`unexplored`) along an allowed
        direction; None when there is a wall to learn or nothing is flagged."""
        prims = view.map.primitives
        if not prims or any(self.wanted(view, mp) for mp in prims):
            return None
        spots = np.vstack([self.uncovered(view), self.unexplored(view)])
        if not len(spots):
            return None
        v = spots - view.position
        dist = np.linalg.norm(v, axis=1)
        ok = dist > self.min_travel
        u = v / np.where(ok, dist, 1.0)[:, None]
        away = self._wall_normal(view)
        if away is not None:
            ok &= u @ away >= np.cos(self.allowed_half_angle)
        if self._bumped and self._last_free is not None:
            ok &= u @ self._last_free >= 0.0
        if not np.any(ok):
            return None
        j = int(np.argmin(np.where(ok, dist, np.inf)))
        self.last_scores = {"coverage": spots[j]}
        return Line(u[j], max_travel=float(dist[j]) + self.free_coverage)

    def _new_lattice(self, point: FloatArray, free: FloatArray) -> UsdLattice:
        return UsdLattice(self.spacing, point, free, self.rng, arc_lead=self.arc_lead)

    def _take_lattice(self, path: list[Motion], trial: UsdLattice) -> list[Motion]:
        self._pending_lattice = trial
        self._last_kind = "usd"
        return path

    # -- learning ----------------------------------------------------------------------------
    def observe(self, outcome: Outcome, view: View) -> None:
        if outcome.results:
            self.visited.append(np.asarray(outcome.results[-1].end, dtype=float))
            for r in outcome.results:
                self._travelled.append(_resample(np.asarray(r.path, dtype=float), _PATH_STEP))
        hit = outcome.touch_result
        upd = outcome.update
        if self._last_kind == "usd" and self._pending_lattice is not None:
            self.lattice = self._pending_lattice
            via_arc = hit is not None and len(outcome.results) == 2
            point = None if hit is None else hit.touch.point
            if (
                self.lattice_on_unknown
                and point is not None
                and self.off_map(view, self.lattice.points[0])
                and not self.off_map(view, np.asarray(point, dtype=float))
            ):
                # a lattice growing on a wall the map does not know yet met a wall it knows
                # (the body cylinder next to the plate being seeded): not a vertex of it
                point = None
            self.lattice.observe(point, via_arc, None if upd is None else upd.index)
        self._pending_lattice = None
        if self._aim is not None:
            self._judge_aim(hit, view)
        self._bumped = hit is not None and outcome.length < self.min_travel
        if hit is None:
            return
        point = np.asarray(hit.touch.point, dtype=float)
        self._last_touch = point
        self._last_free = -np.asarray(hit.touch.approach, dtype=float)
        if upd is not None and upd.index is not None:
            self._free_at[int(upd.index)] = self._last_free
        if upd is None or not self.off_map(view, point):
            return
        if self.lattice is not None and not self.lattice.exhausted:
            near = np.min(np.linalg.norm(np.asarray(self.lattice.points) - point, axis=1))
            if near < 2.0 * self.spacing:
                return  # still growing the lattice on this surface
        self.lattice = self._new_lattice(point, self._last_free)
        self.lattice.set_seed_index(upd.index)
        if upd.index is not None:
            self._reseeded.add(int(upd.index))

    def _judge_aim(self, hit: Any, view: View) -> None:
        """Judge the last line's prediction: no contact, or a contact off the aimed primitive's
        surface, is a *miss* there (:meth:`holes`)."""
        pid, x = self._aim  # type: ignore[misc]
        self._aim = None
        mp = next((m for m in view.map.primitives if m.id == pid), None)
        if mp is None:
            return
        if hit is not None:
            lim = view.map.gate * view.map.sigma * np.sqrt(2.0)
            d = abs(float(mp.primitive.signed_distance(np.asarray(hit.touch.point)[None, :])[0]))
            if d <= lim:
                return
        self._missed.setdefault(pid, []).append(np.asarray(x, dtype=float))

    @staticmethod
    def off_map(view: View, point: FloatArray) -> bool:
        """Whether no map primitive's *surface* passes within the noise gate of ``point``.

        Unlike the map's own gate this ignores the proximity to a primitive's support: a touch
        on a known surface far from its other touches is not a new wall.
        """
        lim = view.map.gate * view.map.sigma * np.sqrt(2.0)
        p = np.asarray(point, dtype=float)[None, :]
        return all(abs(float(m.primitive.signed_distance(p)[0])) > lim for m in view.map.primitives)

    # -- truth-free completeness -------------------------------------------------------------
    def _complete_rays(self, view: View) -> Iterator[tuple[FloatArray, ...]]:
        """Per sampled visited position ``p``: ``(p, dirs, room, t, which)`` of the fixed
        completeness rays (see :meth:`uncovered`)."""
        prims = view.map.primitives
        visited = np.asarray([*self.visited, view.position]).reshape(-1, 3)
        step = max(1, len(visited) // _COMPLETE_POSITIONS)
        sides = self.free_sides(view, from_touches=self.touch_sides)
        dirs = fibonacci_directions(_COMPLETE_RAYS)
        holes = self.holes(view) if self.complete_trims in ("misses", "all") else None
        unions = self.unions(view, sides) if self.complete_trims in ("unions", "all") else None
        for p in visited[::step]:
            room = view.workspace.exit_distance(np.broadcast_to(p, dirs.shape), dirs)
            t, which = first_exits(
                [m.primitive for m in prims], sides, p, dirs, room,
                holes=holes, hole_radius=self.miss_radius,
                unions=unions, union_margin=self.union_margin,
            )
            yield p, dirs, room, t, which

    def uncovered(self, view: View) -> FloatArray:
        """Contacts the map predicts along a fixed set of rays from visited positions that lie
        farther than ``coverage`` from every touch (on a sphere: ``sphere_coverage`` times its
        radius, if less), shape (K, 3) [m]."""
        out = list(self._uncovered(view))
        return np.vstack(out) if out else np.empty((0, 3))

    def _uncovered(self, view: View) -> Iterator[FloatArray]:
        """:meth:`uncovered`, one visited position at a time (lazily, so that :meth:`complete`
        stops at the first one)."""
        pts = view.map.points
        if not view.map.primitives or not len(pts):
            return
        reach = np.array([self._covered_within(mp.primitive) for mp in view.map.primitives])
        caps = self.caps(view)
        for p, dirs, _room, t, which in self._complete_rays(view):
            hit = which >= 0
            for k, (centre, axis) in caps.items():
                on = hit & (which == k)
                x = p + t[on, None] * dirs[on]
                hit[np.flatnonzero(on)[(x - centre) @ axis > 0.0]] = False
            if not np.any(hit):
                continue
            x = p + t[hit, None] * dirs[hit]
            near = np.min(np.linalg.norm(x[:, None, :] - pts[None, :, :], axis=2), axis=1)
            far = near > reach[which[hit]]
            if np.any(far):
                yield x[far]

    @staticmethod
    def caps(view: View) -> dict[int, tuple[FloatArray, FloatArray]]:
        """Spheres the map has fitted tangent to a cylinder (relation
        ``sphere-tangent-cylinder``): a cap closing the bore, a wall only on the far side of
        its equator from the bore. By index into ``view.map.primitives``:
        ``(centre (3,), axis (3,))`` with the axis pointing into the bore, so the sphere is a
        wall only where ``(x − centre)·axis <= 0``."""
        prims = view.map.primitives
        index = {mp.id: i for i, mp in enumerate(prims)}
        out: dict[int, tuple[FloatArray, FloatArray]] = {}
        for i, mp in enumerate(prims):
            if mp.kind != "sphere":
                continue
            for rel in mp.relations:
                j = index.get(rel.partner)
                if rel.relation != "sphere-tangent-cylinder" or j is None:
                    continue
                centre = np.asarray(mp.primitive.center, dtype=float)
                axis = np.asarray(prims[j].primitive.axis, dtype=float)
                bore = view.map.points[prims[j].indices] - centre
                out[i] = (centre, axis if float(np.mean(bore @ axis)) >= 0.0 else -axis)
        return out

    def _covered_within(self, primitive: Any) -> float:
        """Distance from a touch within which the completeness test counts a predicted
        contact on ``primitive`` as covered [m]."""
        if primitive.kind == "sphere":
            return min(self.coverage, self.sphere_coverage * float(primitive.radius))
        return self.coverage

    def unexplored(self, view: View) -> FloatArray:
        """Free space the map claims but the tip has not verified, shape (K, 3) [m].

        Along the completeness rays on which the map predicts no contact (rays into the rock
        of a wall the tip rests against excluded), the point ``min(room, max_unknown)`` ahead
        (``room``: the workspace exit) when it is farther than ``free_coverage`` from the path
        the tip has travelled. A wall the map has not found yet (a plate closing an
        open-ended cylinder, a cap the cylinder's fit absorbed) leaves such points: the map
        says "free" where the tip has never been.
        """
        out = list(self._unexplored(view))
        return np.vstack(out) if out else np.empty((0, 3))

    def _unexplored(self, view: View) -> Iterator[FloatArray]:
        """:meth:`unexplored`, one visited position at a time (lazily)."""
        if not view.map.primitives or not self._travelled:
            return
        tree = self._travelled_tree()
        sides = self.free_sides(view, from_touches=True)
        prims = view.map.primitives
        for p, dirs, room, _t, which in self._complete_rays(view):
            free = (which < 0) & (room > self.min_travel)
            ahead = p + _FREE_STEP * dirs
            for mp, side in zip(prims, sides, strict=True):
                if abs(float(mp.primitive.signed_distance(p[None, :])[0])) < _FREE_STEP:
                    # the tip rests against this wall: rays into its rock are no free direction
                    free &= np.sign(mp.primitive.signed_distance(ahead)) == side
            if not np.any(free):
                continue
            q = p + np.minimum(room[free], self.max_unknown)[:, None] * dirs[free]
            near, _ = tree.query(q, distance_upper_bound=self.free_coverage)
            if not np.all(np.isfinite(near)):
                yield q[~np.isfinite(near)]

    def complete(self, view: View) -> bool:
        """No unexplained touch pending, no predicted contact left uncovered and no free
        direction left unexplored (see the module docstring)."""
        pts = view.map.points
        if any(self.off_map(view, pts[i]) for i in np.flatnonzero(view.map.assignment < 0)):
            return False
        if next(self._uncovered(view), None) is not None:
            return False
        return next(self._unexplored(view), None) is None
