"""Truth-free completeness (:meth:`Completeness.complete`, used by the loop's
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
   absorbed — which (1) and (2) cannot see. A point the tip was sent to (``coverage_mode``)
   and could not reach, because a wall stopped the line on the way, is accounted for: the
   touch shows the map's free space wrong there, not a wall left unseen.

Only the map, the touches and the tip's own path are used: a robot can evaluate it.

The test is a mixin of :class:`~tactile_opt.exploration.info_gain.InfoGainSearch` (it reads the
strategy's ``coverage``, ``sphere_coverage``, ``max_unknown``, ``free_coverage`` and
``complete_trims`` options and its predicted walls).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.information import first_exits
from tactile_opt.exploration.predicted_walls import (
    _FREE_STEP,
    PredictedWalls,
    fibonacci_directions,
)
from tactile_opt.exploration.strategy import View
from tactile_opt.exploration.sweeps import WallSweeps, smallest_radius

__all__ = ["Completeness"]

#: Rays per visited position of the completeness check, and positions it samples.
_COMPLETE_RAYS = 48
_COMPLETE_POSITIONS = 24


class Completeness(WallSweeps, PredictedWalls):
    """The truth-free completeness test (module docstring)."""

    coverage: float
    sphere_coverage: float
    bore_coverage: float
    max_unknown: float
    min_travel: float
    touch_sides: bool
    complete_trims: str
    verify_by_motion: bool
    #: Free-space spots a line aimed at them could not reach: a touch on the way (m, 3) [m].
    _blocked: list[FloatArray]

    def _complete_rays(self, view: View) -> Iterator[tuple[FloatArray, ...]]:
        """Per sampled visited position ``p``: ``(p, dirs, room, t, which)`` of the fixed
        completeness rays (see :meth:`uncovered`)."""
        prims = view.map.primitives
        visited = np.asarray([*self.visited, view.position]).reshape(-1, 3)
        step = max(1, len(visited) // _COMPLETE_POSITIONS)
        sides = self.free_sides(view, from_touches=self.touch_sides)
        dirs = fibonacci_directions(_COMPLETE_RAYS)
        if self.complete_trims in ("misses", "all"):
            holes = self.holes(view)
        else:  # where a slide lost the wall there is an opening, whatever the trims
            holes = self.departure_holes(view)
        unions = self.unions(view, sides) if self.complete_trims in ("unions", "all") else None
        sections = self.sections(view)
        touched = self.touch_trees(view)
        for p in visited[::step]:
            room = view.workspace.exit_distance(np.broadcast_to(p, dirs.shape), dirs)
            t, which = first_exits(
                [m.primitive for m in prims],
                sides,
                p,
                dirs,
                room,
                holes=holes,
                hole_radius=self.miss_radius,
                unions=unions,
                union_margin=self.union_margin,
                sections=sections,
                touched=touched,
                touched_radius=self.min_separation,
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
        from scipy.spatial import cKDTree

        tree = cKDTree(np.vstack([pts, self.held_points()]))  # a slid wall is a touched wall
        for _p, dirs, x, which in self._predicted(view):
            near, _ = tree.query(x)
            far = near > reach[which]
            if np.any(far) and self.verify_by_motion:
                far[far] = ~self._swept(x[far], dirs[far])
            if np.any(far):
                yield x[far]

    def _predicted(self, view: View) -> Iterator[tuple[FloatArray, ...]]:
        """Per sampled visited position, ``(p, dirs, x, which)``: the contacts ``x`` (K, 3)
        the map predicts along the completeness rays ``dirs`` (K, 3) on map primitives
        ``which`` (K,), the far hemisphere of a cap excluded (:meth:`caps`)."""
        caps = self.caps(view)
        for p, dirs, _room, t, which in self._complete_rays(view):
            hit = which >= 0
            for k, (centre, axis) in caps.items():
                on = hit & (which == k)
                x = p + t[on, None] * dirs[on]
                hit[np.flatnonzero(on)[(x - centre) @ axis > 0.0]] = False
            if np.any(hit):
                yield p, dirs[hit], p + t[hit, None] * dirs[hit], which[hit]

    def unswept_contacts(self, view: View) -> tuple[FloatArray, np.ndarray]:
        """Predicted contacts on bores that no slide has passed within its sweep radius of
        (:meth:`~tactile_opt.exploration.sweeps.WallSweeps.unswept`): ``(points (K, 3),
        primitive index (K,))``; empty unless :meth:`sweeping`."""
        out, idx = list(self._unswept(view)), []
        if not out:
            return np.empty((0, 3)), np.empty(0, dtype=int)
        idx = [w for _, w in out]
        return np.vstack([x for x, _ in out]), np.concatenate(idx)

    def _unswept(self, view: View) -> Iterator[tuple[FloatArray, np.ndarray]]:
        if not self.sweeping(view) or not view.map.primitives:
            return
        for _p, _dirs, x, which in self._predicted(view):
            flag = self.unswept(view, x, which)
            if np.any(flag):
                yield x[flag], which[flag]

    def _swept(self, contacts: FloatArray, directions: FloatArray) -> np.ndarray:
        """Whether the tip's path has passed within ``free_coverage`` of the point half
        ``free_coverage`` short of each predicted contact (K, 3) along its ray (K, 3) without
        touching: the wall is verified where the map puts it by motion alone."""
        tree = self._travelled_tree()
        if tree is None:
            return np.zeros(len(contacts), dtype=bool)
        standoff = contacts - 0.5 * self.free_coverage * directions
        dist, _ = tree.query(standoff, distance_upper_bound=self.free_coverage)
        return np.isfinite(dist)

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
        contact on ``primitive`` as covered [m]: ``coverage``, on a sphere at most
        ``sphere_coverage`` times its radius, on another curved wall at most
        ``bore_coverage`` times its smallest radius when that is set (a pipe of 0.1 m radius
        is covered all round by four touches at the plain 0.25 m, and a tee's branch mouth
        can be passed over; 0.5 finds it, at touches that grow as the inverse square)."""
        if primitive.kind == "sphere":
            return min(self.coverage, self.sphere_coverage * float(primitive.radius))
        radius = smallest_radius(primitive)
        if radius is None or self.bore_coverage <= 0.0:
            return self.coverage
        return min(self.coverage, self.bore_coverage * radius)

    def unexplored(self, view: View) -> FloatArray:
        """Free space the map claims but the tip has not verified, shape (K, 3) [m].

        Along the completeness rays on which the map predicts no contact (rays into the rock
        of a wall the tip rests against excluded), the point ``min(room, max_unknown)`` ahead
        (``room``: the workspace exit) when it is farther than ``free_coverage`` from the path
        the tip has travelled. A wall the map has not found yet (a plate closing an
        open-ended cylinder, a cap the cylinder's fit absorbed) leaves such points: the map
        says "free" where the tip has never been. Also the free space behind each place a
        slide lost the wall (:meth:`~.sweeps.WallSweeps.departure_spots`).
        """
        out = list(self._unexplored_or_behind(view))
        return np.vstack(out) if out else np.empty((0, 3))

    def _unexplored_or_behind(self, view: View) -> Iterator[FloatArray]:
        yield from self._unexplored(view)
        behind = self.departure_spots(view)
        if len(behind):
            yield behind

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
            q = q[~np.isfinite(near)]
            if len(q) and self._blocked:
                gap = np.linalg.norm(q[:, None, :] - np.asarray(self._blocked)[None], axis=2)
                q = q[np.min(gap, axis=1) > self.free_coverage]
            if len(q):
                yield q

    def complete(self, view: View) -> bool:
        """No unexplained touch pending, no predicted contact left uncovered and no free
        direction left unexplored (see the module docstring)."""
        pts = view.map.points
        if any(self.off_map(view, pts[i]) for i in np.flatnonzero(view.map.assignment < 0)):
            return False
        if next(self._uncovered(view), None) is not None:
            return False
        if next(self._unswept(view), None) is not None:
            return False
        if len(self.disagreements(view)):
            return False
        return next(self._unexplored_or_behind(view), None) is None
