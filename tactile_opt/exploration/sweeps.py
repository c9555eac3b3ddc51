"""Wall sweeps: the truth-free stop verifies a bore's wall by sliding along it, not by a lattice
of touches.

A touch shows the wall at one point. An opening in a bore's wall narrower than the spacing of
the touches (a tee's branch mouth, a junction's lateral) can be passed over, and the map then
stops with the branch missing: 12 of 20 tee runs and 3 of 20 junction runs did
(``benchmarks/results/field_mode.md`` before sweeps). An impedance-controlled arm can instead
keep the tip pressed on the wall and move it (:class:`~tactile_opt.exploration.motions.Slide`):
the wall holds the tip where the map predicts it, and where it does not (an opening) the tip
gives way and the slide ends there.

With ``sweep_pitch`` ``s`` (relative to the bore's radius ``r``) and a prober that can slide
(``View.slides``):

* the completeness test asks every contact it predicts on a bore (cylinder, elliptic
  cylinder, cone) to lie within ``s·r/2`` of a slid path (:meth:`WallSweeps.unswept`): any
  opening that holds a disc of radius ``s·r/2`` meets a slide. A slid path also covers the
  wall as a touch does (:meth:`WallSweeps.held_points`);
* ``coverage_mode`` slides a helix of pitch ``s·r`` over the band of the bore where such
  contacts are flagged (:meth:`WallSweeps.sweep_path`), within the workspace, on the bore's
  own section of a fitting and at least ``union_margin`` outside the bores the map joins it
  to (just inside one there is no wall, and at a shallow seam the approach would run on to
  the joined bore's wall);
* a slide also reads where the wall is: a stretch of ``_WINDOW`` held points whose median
  distance from the map's surface exceeds ``_OFF_MAP`` (2 σ) says the map is wrong there (a
  cylinder fitted to touches on one side of an oval bore); the completeness test then asks
  for a touch there (:meth:`WallSweeps.disagreements`), which the fit takes in;
* where the wall gives way (a *departure*) the bore is not predicted within ``miss_radius``
  (a miss), and the free space behind it is flagged for lines that look in
  (:meth:`WallSweeps.departure_spots`): into the opening and tilted 45° to its sides, where
  the branch's wall is.

The mixin belongs to :class:`~tactile_opt.exploration.info_gain.InfoGainSearch` and reads its
options (``sweep_pitch``, ``miss_radius``, ``max_unknown``, ``free_coverage``,
``union_margin``) and record (``_missed``, ``_travelled``, ``_blocked``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.motions import Line, Motion, MoveTo, Slide
from tactile_opt.exploration.strategy import Outcome, View
from tactile_opt.geometry.frames import orthonormal_frame

__all__ = ["SWEPT_KINDS", "WallSweeps"]

#: Kinds a sweep slides along: bores with an axis.
SWEPT_KINDS = frozenset({"cylinder", "elliptic_cylinder", "cone"})
#: Spacing of a slide's commanded points [m], its press beyond the wall [m], the standoff of
#: its approach [m], how far beyond the predicted wall the approach still looks for it (the
#: map far from its touches can be centimetres off; the slide then follows the wall itself)
#: [m], and the shortest slide worth its approach (points).
_STEP = 0.005
_PRESS = 0.005
_STANDOFF = 0.02
_APPROACH = 0.04
_MIN_POINTS = 10
#: Tilt of the side lines into an opening [rad] and their length cap [m].
_TILT = math.radians(45.0)
_LOOK = 0.3
#: A departure within this of another curved map primitive's surface (or on its free side)
#: is explained by it [m].
_EXPLAINED = 0.01
#: Held points per stretch whose median distance from the map is checked, the distance (in
#: units of the noise σ) beyond which the stretch disagrees with the map, and the radius (as
#: a share of ``coverage``) within which a later touch settles a disagreement.
_WINDOW = 20
_OFF_MAP = 2.0
_SETTLE = 0.5


class WallSweeps:
    """Slides that verify bore walls for the truth-free stop (module docstring)."""

    sweep_pitch: float
    miss_radius: float
    max_unknown: float
    free_coverage: float
    _missed: dict[int, list[FloatArray]]
    _blocked: list[FloatArray]
    _sweep_plan: tuple[int, FloatArray, FloatArray, int] | None
    _held: list[FloatArray]
    _tried: list[FloatArray]
    _departures: list[tuple[int, FloatArray, FloatArray, FloatArray]]
    _sweep_tree: tuple[int, Any] | None

    def _init_sweeps(self) -> None:
        self._sweep_plan = None
        self._held = []
        self._tried = []
        self._departures = []
        self._closed: set[int] = set()
        self._look: int | None = None
        self._sweep_tree = None
        #: held stretches: (median point (3,), points (_WINDOW, 3), touches in the map then)
        self._stretches: list[tuple[FloatArray, FloatArray, int]] = []

    def open_departures(self, view: View) -> list[tuple[int, Any, FloatArray]]:
        """The places a slide lost the wall that are still open, with the free space behind
        each that no line has looked into: ``[(index, departure, spots (K, 3))]``, a
        departure as ``(primitive id, point (3,), into (3,), along (3,))``.

        A departure is closed once it lies on the free side of another curved map primitive,
        or within ``_EXPLAINED`` of its surface (the branch whose mouth it was is mapped; the
        union of the two bores says where the wall is open), or once every line into it has
        been travelled or met a wall (:meth:`_behind`: nothing there the map lacks), or
        once a look into it touched a wall off the map (:meth:`observe_look`)."""
        if not self._departures:
            return []
        prims = view.map.primitives
        sides = self.free_sides(view, from_touches=True)  # type: ignore[attr-defined]
        out = []
        for i, dep in enumerate(self._departures):
            if i in self._closed:
                continue
            pid, point = dep[0], dep[1]
            explained = any(
                mp.id != pid
                and mp.kind != "plane"
                and float(side * mp.primitive.signed_distance(point[None, :])[0]) > -_EXPLAINED
                for mp, side in zip(prims, sides, strict=True)
            )
            if explained:
                continue
            spots = self._behind(view, dep)
            if len(spots):
                out.append((i, dep, spots))
        return out

    def departure_holes(self, view: View) -> list[Any] | None:
        """Per map primitive, a k-d tree of the open places a slide along it lost the wall
        (:meth:`open_departures`), or None: the completeness rays do not predict that
        primitive within ``miss_radius`` of them. None when there is none."""
        live = [dep for _i, dep, _spots in self.open_departures(view)]
        if not live:
            return None
        from scipy.spatial import cKDTree

        out: list[Any] = []
        for m in view.map.primitives:
            pts = [d[1] for d in live if d[0] == m.id]
            out.append(cKDTree(np.asarray(pts)) if pts else None)
        return out

    def sweeping(self, view: View) -> bool:
        """Whether sweeps verify the bores: ``sweep_pitch > 0`` and the prober can slide."""
        return self.sweep_pitch > 0.0 and bool(getattr(view, "slides", False))

    def sweep_radius(self, primitive: Any, at: FloatArray | None = None) -> float:
        """Half the stripe spacing of a bore's sweep, ``sweep_pitch · r / 2`` [m] (``r``: its
        smallest radius; for a cone, the mean distance of ``at`` (K, 3) from its axis)."""
        return 0.5 * self.sweep_pitch * _radius(primitive, at)

    def held_points(self) -> FloatArray:
        """Commanded tip centres where slides held the tip on a wall, shape (M, 3) [m]."""
        return np.vstack(self._held) if self._held else np.empty((0, 3))

    def _swept_tree(self) -> Any:
        parts = [*self._held, *self._tried]
        if not parts:
            return None
        if self._sweep_tree is None or self._sweep_tree[0] != len(parts):
            from scipy.spatial import cKDTree

            self._sweep_tree = (len(parts), cKDTree(np.vstack(parts)))
        return self._sweep_tree[1]

    def swept(self, points: FloatArray, radius: FloatArray) -> np.ndarray:
        """Whether each of ``points`` (K, 3) lies within ``radius`` (K,) of a slid (or tried)
        path [m]."""
        tree = self._swept_tree()
        if tree is None or not len(points):
            return np.zeros(len(points), dtype=bool)
        dist, _ = tree.query(points, distance_upper_bound=float(np.max(radius)) + 1e-9)
        return dist <= radius

    def departure_spots(self, view: View) -> FloatArray:
        """Free space behind the open departures (:meth:`open_departures`) that no line has
        looked into, shape (K, 3) [m]."""
        spots = [q for _i, _dep, q in self.open_departures(view)]
        return np.vstack(spots) if spots else np.empty((0, 3))

    def departure_path(self, view: View, start: FloatArray) -> list[Motion] | None:
        """A look into the first open departure (:meth:`open_departures`): a straight move
        back to where the wall gave way, then a line to a spot behind it (``_cover_aim``,
        so that a wall met on the way settles the spot). A departure the map predicts a
        wall on the way to is given up (its spots booked as blocked). None when no
        departure is open."""
        for i, (_pid, point, into, _along), spots in self.open_departures(view):
            mouth = point - (_PRESS + 0.5 * _STANDOFF) * into
            if not self._clear(view, start, mouth):
                self._blocked.extend(spots)
                continue
            spot = spots[0]
            v = spot - mouth
            dist = float(np.linalg.norm(v))
            self._cover_aim = spot  # type: ignore[attr-defined]
            self._look = i
            return [MoveTo(mouth), Line(v / dist, max_travel=dist + self.free_coverage)]
        return None

    def observe_look(self, point: FloatArray | None, view: View) -> None:
        """After a look into a departure: a touch off every map surface (the wall behind
        the opening, which the map now seeds a lattice on) closes that departure."""
        i, self._look = self._look, None
        if i is not None and point is not None and self.off_map(view, point):  # type: ignore[attr-defined]
            self._closed.add(i)

    def _behind(self, view: View, dep: Any) -> FloatArray:
        """The spots behind one departure not settled yet, shape (K, 3) [m]:
        ``min(max_unknown, 0.3)`` m into the opening, straight and tilted 45° four ways, in
        the workspace; settled when the travelled path passes within ``free_coverage`` of a
        spot or a line aimed at it met a wall."""
        _pid, point, into, along = dep
        look = min(self.max_unknown, _LOOK)
        side = np.cross(into, along)
        tilted = [
            math.cos(_TILT) * into + math.sin(_TILT) * v for v in (along, -along, side, -side)
        ]
        q = point + look * np.asarray([into, *tilted])
        q = q[view.workspace.contains(q)]
        tree = self._travelled_tree()  # type: ignore[attr-defined]
        if tree is not None and len(q):
            near, _ = tree.query(q, distance_upper_bound=self.free_coverage)
            q = q[~np.isfinite(near)]
        if len(q) and self._blocked:
            gap = np.linalg.norm(q[:, None, :] - np.asarray(self._blocked)[None], axis=2)
            q = q[np.min(gap, axis=1) > self.free_coverage]
        return q

    def unswept(self, view: View, contacts: FloatArray, which: np.ndarray) -> np.ndarray:
        """Which predicted ``contacts`` (K, 3) on map primitives ``which`` (K,) lie on a bore,
        in the workspace, farther than its :meth:`sweep_radius` from every slid path."""
        prims = view.map.primitives
        bore = np.array([prims[int(k)].kind in SWEPT_KINDS for k in which], dtype=bool)
        if not np.any(bore):
            return bore
        radius = np.zeros(len(which))
        for i in np.flatnonzero(bore):
            radius[i] = self.sweep_radius(prims[int(which[i])].primitive, contacts[i][None])
        out = bore & view.workspace.contains(contacts)
        out[out] = ~self.swept(contacts[out], radius[out])
        return out

    def sweep_path(
        self, view: View, spots: FloatArray, which: np.ndarray, start: FloatArray
    ) -> list[Motion] | None:
        """A slide over the band of the bore with the most unswept ``spots`` (K, 3) (on map
        primitives ``which`` (K,)): the helix of pitch ``2 · sweep_radius`` through that band,
        kept where it can be a wall and is not swept yet, the piece nearest the tip whose
        approach from ``start`` (3,) the map predicts no wall on. Spots of a bore that no
        such piece reaches (the workspace's edge, a slide too short to make) are given up:
        booked as tried, so that the completeness test does not wait for them. None when
        nothing is left to slide."""
        prims = view.map.primitives
        kinds = np.unique(which)
        counts = [int(np.count_nonzero(which == k)) for k in kinds]
        for k in kinds[np.argsort(counts)[::-1]]:
            for points, normals in self._helix_runs(view, int(k), spots[which == k]):
                approach = points[0] - _STANDOFF * normals[0]
                if not self._clear(view, start, approach):
                    continue
                self._sweep_plan = (prims[int(k)].id, points, normals, 2)
                return [
                    MoveTo(approach),
                    Slide(points, normals, press=_PRESS, reach=_STANDOFF + _APPROACH),
                ]
            self._tried.append(spots[which == k])
        return None

    def _clear(self, view: View, start: FloatArray, target: FloatArray) -> bool:
        """Whether the map predicts no wall on the straight move from ``start`` to
        ``target``."""
        v = target - start
        dist = float(np.linalg.norm(v))
        if dist < 1e-9:
            return True
        t, _ = self.predicted_contacts(  # type: ignore[attr-defined]
            view, (v / dist)[None, :], np.array([dist]), start
        )
        return not float(t[0]) < dist

    def _helix_runs(
        self, view: View, k: int, spots: FloatArray
    ) -> list[tuple[FloatArray, FloatArray]]:
        """Pieces of the helix through the band of ``spots`` on map primitive ``k`` that can
        be slid, nearest the tip first, each oriented to start at its end nearer the tip."""
        mp = view.map.primitives[k]
        prim = mp.primitive
        axis = np.asarray(prim.axis, dtype=float)
        origin = np.asarray(getattr(prim, "point", getattr(prim, "apex", None)), dtype=float)
        r = _radius(prim, spots)
        pitch = 2.0 * self.sweep_radius(prim, spots)
        h = (spots - origin) @ axis
        lo, hi = float(np.min(h)) - 0.5 * pitch, float(np.max(h)) + 0.5 * pitch
        turns = (hi - lo) / pitch
        n = max(2, math.ceil(2.0 * math.pi * r * math.hypot(turns, 1.0) / _STEP))
        u, v = orthonormal_frame(axis)
        # one helix per bore, whatever the band: its phase is fixed by the height along the
        # axis, so that what earlier slides covered is exactly what this one skips
        hh = np.linspace(lo, hi, n)
        theta = 2.0 * math.pi * hh / pitch
        guess = origin + hh[:, None] * axis + r * (
            np.cos(theta)[:, None] * u + np.sin(theta)[:, None] * v
        )
        points = np.asarray(prim.project(guess), dtype=float)
        side = self.free_sides(view, from_touches=True)[k]  # type: ignore[attr-defined]
        normals = -side * np.asarray(prim.normal_at(points), dtype=float)
        keep = np.all(np.isfinite(normals), axis=1) & view.workspace.contains(points)
        keep &= self._can_be_wall(view, k, points)
        keep[keep] &= ~self.swept(points[keep], np.full(int(keep.sum()), 0.4 * pitch))
        # the projection jumps where the surface folds (a cone's apex): cut the path there
        jump = np.linalg.norm(np.diff(points, axis=0), axis=1) > 0.02
        keep[1:] &= ~jump
        out = []
        for i, j in _runs(keep, points, view.position):
            pts, nrm = points[i:j], normals[i:j]
            if np.linalg.norm(pts[-1] - view.position) < np.linalg.norm(pts[0] - view.position):
                pts, nrm = pts[::-1], nrm[::-1]
            out.append((pts, nrm))
        return out

    def _can_be_wall(self, view: View, k: int, points: FloatArray) -> np.ndarray:
        """Points of primitive ``k`` that can be its wall: on its side of the seams of a
        fitting's pieces, not deep inside a bore the map joins it to, not in a hole."""
        keep = np.ones(len(points), dtype=bool)
        for point, normal in self.sections(view)[k]:  # type: ignore[attr-defined]
            keep &= (points - point) @ normal >= 0.0
        sides = self.free_sides(view, from_touches=True)  # type: ignore[attr-defined]
        prims = view.map.primitives
        for j in self.unions(view, sides)[k]:  # type: ignore[attr-defined]
            # outside the joined bore by the margin: a helix point just inside it is no wall,
            # and the approach to it runs on, at a shallow seam, to the joined bore's wall
            # 15–30 mm beyond (the slide then starts off its path and stops at once)
            depth = sides[j] * prims[j].primitive.signed_distance(points)
            keep &= ~(depth > -self.union_margin)  # type: ignore[attr-defined]
        holes = self._missed.get(prims[k].id)
        if holes:
            gap = np.linalg.norm(points[:, None, :] - np.asarray(holes)[None], axis=2)
            keep &= np.min(gap, axis=1) > self.miss_radius
        return keep

    def disagreements(self, view: View) -> FloatArray:
        """Held stretches where the wall the slide read is not where the map puts it and no
        touch has been taken since within ``_SETTLE · coverage``, shape (K, 3) [m] (each
        stretch's median point): the median distance of its points from the nearest map
        surface exceeds ``_OFF_MAP · σ``."""
        prims = view.map.primitives
        if not self._stretches or not prims:
            return np.empty((0, 3))
        pts = view.map.points
        limit = _OFF_MAP * view.map.sigma
        settle = _SETTLE * self.coverage  # type: ignore[attr-defined]
        out = []
        for centre, part, n_then in self._stretches:
            later = pts[n_then:]
            if len(later) and float(np.min(np.linalg.norm(later - centre, axis=1))) <= settle:
                continue
            off = min(
                abs(float(np.median(mp.primitive.signed_distance(part)))) for mp in prims
            )
            if off > limit:
                out.append(centre)
        return np.asarray(out) if out else np.empty((0, 3))

    def observe_sweep(self, outcome: Outcome, n_points: int) -> bool:
        """Book the outcome of a sweep path (held path and its stretches, tried points, a
        departure); whether the last path was one. ``n_points``: the touches in the map
        before the path (a later touch settles a stretch's disagreement).

        The planned points count as tried up to where the slide ended, and on: all of them
        when it slid to the end or never began (a wall met on the way to it); ``_MIN_POINTS``
        more at the workspace's edge, twice that after a wall across the path (the next
        slide starts past it), none after a departure (the next starts past the hole)."""
        plan, self._sweep_plan = self._sweep_plan, None
        if plan is None:
            return False
        pid, points, normals, n_motions = plan
        last = outcome.results[-1] if outcome.results else None
        slid = last is not None and len(outcome.results) == n_motions
        held = np.asarray(last.held) if slid else np.empty((0, 3))
        if len(held):
            self._held.append(held)
        k = len(held)
        for j in range(0, len(held) - _WINDOW + 1, _WINDOW):
            part = held[j : j + _WINDOW]
            self._stretches.append((np.median(part, axis=0), part, int(n_points)))
        if not slid or last.status == "slid":
            self._tried.append(points)
        elif last.departure is not None:
            self._tried.append(points[: k + 1])
            into = normals[min(k, len(points) - 1)]
            along = points[min(k + 1, len(points) - 1)] - points[max(k - 1, 0)]
            along = along - (along @ into) * into
            along /= max(float(np.linalg.norm(along)), 1e-12)
            self._missed.setdefault(pid, []).append(points[min(k, len(points) - 1)])
            self._departures.append((pid, np.asarray(last.departure), into, along))
        else:
            skip = _MIN_POINTS if last.status == "workspace" else 2 * _MIN_POINTS
            self._tried.append(points[: k + skip])
        return True


def smallest_radius(primitive: Any) -> float | None:
    """A curved wall's smallest radius or semi-axis [m], from its dimensions; None for a
    kind without one (a plane; a cone, whose dimension is an angle)."""
    dims = primitive.dimensions()
    radii = [abs(float(v)) for key, v in dims.items() if "radius" in key or key.startswith("semi")]
    return min(radii) if radii else None


def _radius(primitive: Any, at: FloatArray | None) -> float:
    """A bore's smallest radius [m]; a cone's (whose dimension is an angle) at the mean
    distance of the points ``at`` (K, 3) from its axis."""
    radius = smallest_radius(primitive)
    if radius is not None:
        return radius
    axis = np.asarray(primitive.axis, dtype=float)
    rel = np.asarray(at, dtype=float).reshape(-1, 3) - np.asarray(primitive.apex, dtype=float)
    return float(np.mean(np.linalg.norm(rel - (rel @ axis)[:, None] * axis, axis=1)))


def _runs(keep: np.ndarray, points: FloatArray, position: FloatArray) -> list[tuple[int, int]]:
    """The contiguous runs ``[i, j)`` of ``keep`` with at least ``_MIN_POINTS`` points, the
    one whose nearer end is nearest ``position`` first."""
    edges = np.diff(np.concatenate([[0], keep.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    runs = [(int(i), int(j)) for i, j in zip(starts, ends, strict=True) if j - i >= _MIN_POINTS]
    dist = [
        min(np.linalg.norm(points[i] - position), np.linalg.norm(points[j - 1] - position))
        for i, j in runs
    ]
    return [runs[i] for i in np.argsort(dist)]
