r"""Information-driven touch selection (registry name ``info-gain``; numpy + the Best Cone program).

Every path is chosen by maximising, over a finite set of candidate paths ``c``,

.. math::

    J(c) = \frac{I(c) + λ\\, E(c)}{ℓ(c) + ℓ_0}

* ``I(c)`` — the expected information of the predicted contact ``x_c``: the D-optimal
  (default), A-optimal or c-optimal (the limiting judged dimension) gain of
  :func:`~tactile_opt.exploration.information.information_gain`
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

The map's predicted walls (free sides, unions, misses) are
:mod:`~tactile_opt.exploration.predicted_walls`.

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
grows on a wall still wanted, the objective has no information term left to weigh; the tip
then backs off the wall it rests on and goes straight to a place the completeness test below
flags (:meth:`InfoGainSearch.uncovered`, :meth:`InfoGainSearch.unexplored`), along a line that
stays in the workspace and meets no predicted wall on the way: the place whose line settles
the most flagged places per metre (a touch covers the flagged
walls within ``coverage``, a line's end the flagged free space within ``free_coverage``). A
free-space place the line could not reach, a wall touched on the way, is accounted for. This
is on by default when the run stops by the truth-free rule
(:attr:`InfoGainSearch.truth_free_options`). With ``verify_by_motion`` a flagged wall is
approached only to half ``free_coverage`` short of where the map puts it, without a touch:
that shows nothing stands closer, not that the wall is there (an opening passes), so it is
off by default. With ``sweep_pitch`` (truth-free default 1) and a prober that can slide, a
bore's wall is verified by sliding the tip along it instead
(:mod:`~tactile_opt.exploration.sweeps`): the slides come first, the lines then go to what is
still flagged.

The truth-free completeness test that ``stop="confidence"`` asks of this strategy is
:mod:`~tactile_opt.exploration.completeness`.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Sequence
from types import MappingProxyType
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.best_cone import AllowedCone, BestConeSolver

# the predicted-wall model and the completeness test, mixed into the strategy
from tactile_opt.exploration.completeness import Completeness
from tactile_opt.exploration.info_gain_options import InfoGainOptions
from tactile_opt.exploration.information import (
    distance_gradients,
    empty_cone_angles,
    first_exits,
    primitive_information_gain,
)
from tactile_opt.exploration.motions import Line, Motion, MoveTo
from tactile_opt.exploration.phased import current_primitive
from tactile_opt.exploration.predicted_walls import fibonacci_directions
from tactile_opt.exploration.strategy import Outcome, Strategy, View, free_side_normal
from tactile_opt.exploration.usd import UsdLattice

__all__ = ["InfoGainSearch", "fibonacci_directions"]

#: Spacing of the samples kept of the travelled path [m].
_PATH_STEP = 0.02


def _resample(path: FloatArray, step: float) -> FloatArray:
    """Points every ``step`` [m] along a polyline (K, 3), its vertices included, shape (N, 3)."""
    path = path.reshape(-1, 3)
    out = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = int(np.ceil(np.linalg.norm(b - a) / step))
        if n > 0:
            out.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.vstack(out)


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


class InfoGainSearch(Completeness, Strategy):
    """Choose the path of most expected information per metre (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        The strategy's random stream.
    **options
        See :class:`~tactile_opt.exploration.info_gain_options.InfoGainOptions` (25 options,
        e.g. ``criterion``, ``weight`` ``λ`` [nat], ``touch_cost`` ``ℓ_0`` [m], ``coverage``
        [m], ``n_directions``, ``spacing`` [m], ``complete_trims``, ``arc_lead`` [rad]).
    """

    name = "info-gain"
    Options = InfoGainOptions
    #: Under the truth-free stop the tip goes straight to what the completeness test flags,
    #: a line chosen for the flagged places it settles per metre (``coverage_mode``). Not
    #: ``verify_by_motion``: a sweep that stops short of a predicted wall shows that nothing
    #: stands closer, not that the wall is there, and it passed a tee's branch mouth as the
    #: run pipe's wall (a false stop with the branch never touched). ``sweep_pitch`` 1: the
    #: tip slides along each bore in a helix of pitch one radius, which falls into any
    #: opening holding a disc of half that radius (:mod:`~tactile_opt.exploration.sweeps`).
    truth_free_options = MappingProxyType({"coverage_mode": True, "sweep_pitch": 1.0})
    criterion: str
    weight: float
    touch_cost: float
    coverage: float
    sphere_coverage: float
    bore_coverage: float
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
    verify_by_motion: bool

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
        self._cover_aim: FloatArray | None = None
        self._blocked: list[FloatArray] = []
        self.last_scores: dict[str, Any] = {}
        self._init_sweeps()

    # -- the objective ---------------------------------------------------------------------------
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
        t, which = self.predicted_contacts(view, d, room)
        hit = which >= 0
        x = p + np.where(hit, t, 0.0)[:, None] * d
        gain = np.zeros(d.shape[0])
        for k, mp in enumerate(prims):
            sel = which == k
            if not np.any(sel) or not self.wanted(view, mp):
                continue
            g = distance_gradients(mp.primitive, x[sel])
            gain[sel] = primitive_information_gain(
                mp.primitive, mp.covariance, g, view.map.sigma, self.criterion
            )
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

    def predicted_contacts(
        self,
        view: View,
        directions: FloatArray,
        room: FloatArray,
        origin: FloatArray | None = None,
    ) -> tuple[FloatArray, np.ndarray]:
        """Where lines from ``origin`` (3,) [m] (default: the tip) along ``directions``
        (M, 3), each within its ``room`` (M,) [m], first meet a wall the map predicts:
        distance ``t`` (M,) [m] (``inf``: none) and the index into ``view.map.primitives``
        (M,) (-1: none)."""
        sides = self.free_sides(view, from_touches=True)
        return first_exits(
            [m.primitive for m in view.map.primitives],
            sides,
            np.asarray(view.position if origin is None else origin, dtype=float),
            directions,
            room,
            holes=self.holes(view),
            hole_radius=self.miss_radius,
            unions=self.unions(view, sides),
            union_margin=self.union_margin,
            sections=self.sections(view),
            touched=self.touch_trees(view),
            touched_radius=self.min_separation,
        )

    def wanted(self, view: View, mp: Any) -> bool:
        """Whether touches on map primitive ``mp`` still carry information worth a path: it is
        not identified (under the run's rule), and either fewer than ``max_usd_points`` touches
        have failed to identify it or its fit is still adequate (converged: residuals
        consistent with the noise, :mod:`~tactile_opt.fitting.convergence`). Beyond the count
        a fit that fails its χ² test is likely of the wrong kind, and is given up, as Best
        Cone gives up a lattice; an adequate one is a wall whose dimension the noise hides
        longer (a shallow taper's half-angle, a short bend's radius), and is not."""
        if view.identified(mp.id):
            return False
        return mp.n_points < self.max_usd_points or bool(mp.fit.converged)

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
        roomy = view.workspace.exit_distance(p, d) >= self.min_travel
        keep &= roomy
        if np.any(keep):
            return d[keep]
        # the wall and back-off filters leave no direction with room (the tip at the edge of
        # the workspace, facing out): any direction that can move beats one that cannot
        return d[roomy] if np.any(roomy) else d[:1]

    def _roomy_direction(self, view: View) -> FloatArray:
        """A random direction with room to move: from the hemisphere off the last wall if it
        has one, else from anywhere (on the workspace's edge that hemisphere can face out,
        and a line that cannot move is tried again and again)."""
        d = self.random_direction(self._wall_normal(view), view=view)
        room = view.workspace.exit_distance(view.position[None, :], d[None, :])[0]
        return d if room >= self.min_travel else self.random_direction(view=view)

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
        sigma = view.map.sigma
        gain = float(
            primitive_information_gain(mp.primitive, mp.covariance, g, sigma, self.criterion)[0]
        )
        cost = float(np.linalg.norm(np.asarray(start) - view.position)) + self.spacing
        return gain / (cost + self.touch_cost)

    def next_path(self, view: View) -> Sequence[Motion]:
        self._pending_lattice = None
        self._aim = None
        self._cover_aim = None
        self._sweep_plan = None
        self._look = None
        if view.map.n_points == 0:
            self._last_kind = "line"
            return [Line(self.random_direction(view=view))]
        lattice = self._lattice_candidate(view)
        if lattice is None:
            lattice = self._reseed(view) or lattice
        if lattice is not None and self.off_map(view, lattice[1].points[0]):
            # seed phase: the map knows nothing where the lattice grows
            return self._take_lattice(*lattice)
        lattice_score = -np.inf if lattice is None else self._score_lattice(view, *lattice)
        if self.coverage_mode and lattice_score == -np.inf:
            # no lattice, or one left on a wall already identified, which carries nothing: it
            # does not hold the tip back from what the completeness test flags
            cover = self._coverage_path(view)
            if cover is not None:
                self._last_kind = "line"
                return cover
        d = self._directions(view)
        s = self.score_lines(view, d)
        i = int(np.argmax(s["score"]))
        best = float(s["score"][i])
        self.last_scores = {k: v[i] for k, v in s.items()}
        if lattice is not None and lattice_score > best:
            return self._take_lattice(*lattice)
        self._last_kind = "line"
        if s["room"][i] < self.min_travel:  # boxed in at the workspace boundary
            return [Line(self._roomy_direction(view))]
        travel = None if s["primitive"][i] >= 0 else self.max_unknown
        if travel is not None and travel >= s["room"][i]:
            travel = None
        k = int(s["primitive"][i])
        if k >= 0 and self.miss_radius > 0:
            mp = view.map.primitives[k]
            self._aim = (mp.id, np.asarray(view.position) + float(s["t"][i]) * d[i])
        return [Line(d[i], max_travel=travel)]

    def _coverage_path(self, view: View) -> list[Motion] | None:
        """With every mapped wall identified (or given up), a path to a place the
        completeness test flags (:meth:`uncovered`, :meth:`unexplored`; :meth:`_best_spot`):
        a back-off from the wall just touched (``free_coverage``, so that the line may run
        along that wall), then a straight line; None when there is a wall to learn or nothing
        is flagged that a straight line reaches."""
        prims = view.map.primitives
        if not prims or any(self.wanted(view, mp) for mp in prims):
            return None
        if self.sweeping(view):
            lead, start = self._back_off(view)
            look = self.departure_path(view, start)
            if look is not None:
                return [*lead, *look]
            spots, which = self.unswept_contacts(view)
            sweep = self.sweep_path(view, spots, which, start) if len(spots) else None
            if sweep is not None and self._sweep_plan is not None:
                pid, points, normals, _ = self._sweep_plan
                self._sweep_plan = (pid, points, normals, len(lead) + len(sweep))
                return [*lead, *sweep]
        walls = np.vstack([self.uncovered(view), self.disagreements(view)])
        spots = np.vstack([walls, self.unexplored(view)])
        if not len(spots):
            return None
        lead, start = self._back_off(view)
        v = spots - start
        dist = np.linalg.norm(v, axis=1)
        ok = dist > self.min_travel
        u = v / np.where(ok, dist, 1.0)[:, None]
        is_wall = np.arange(len(spots)) < len(walls)
        # verify_by_motion stops short of a flagged wall; a touch aims a little beyond it
        reach = dist - np.where(is_wall & self.verify_by_motion, 0.5 * self.free_coverage, 0.0)
        # the straight line must stay in the workspace (an arm's reach is no convex set: a
        # spot seen from elsewhere may lie behind its inner boundary from here)
        ok &= view.workspace.exit_distance(np.broadcast_to(start, u.shape), u) >= reach - 1e-9
        which = np.full(len(spots), -1)
        if np.any(ok):
            # nor may the map predict a wall on the way: the line would touch it and stop
            # short, the spot unverified, and the same spot would be chosen again
            sel = np.flatnonzero(ok)
            margin = np.where(is_wall[sel], self.free_coverage, 0.0)
            t, which[sel] = self.predicted_contacts(view, u[sel], reach[sel] + margin, start)
            ok[sel] = ~(t < reach[sel] - margin)
        if not np.any(ok):
            return None
        j = self._best_spot(spots, len(walls), dist, ok)
        self.last_scores = {"coverage": spots[j]}
        if not is_wall[j]:
            self._cover_aim = spots[j]
        elif which[j] >= 0 and self.miss_radius > 0 and not self.verify_by_motion:
            # aimed at a predicted wall: no contact there is a miss, a hole in that wall
            self._aim = (prims[int(which[j])].id, spots[j])
        if self.verify_by_motion and is_wall[j]:
            # sweep to just short of the predicted wall: nothing stands closer, no touch
            return [*lead, Line(u[j], max_travel=max(float(reach[j]), self.min_travel))]
        return [*lead, Line(u[j], max_travel=float(dist[j]) + self.free_coverage)]

    def _back_off(self, view: View) -> tuple[list[Motion], FloatArray]:
        """The move off the wall the tip rests on (along its free side, ``free_coverage``
        at most, within the workspace and short of any predicted wall) and where it ends
        (3,) [m]; no move when the tip is in free space."""
        start = np.asarray(view.position, dtype=float)
        away = self._last_free if self._bumped else self._wall_normal(view)
        if away is None:
            return [], start
        away = np.asarray(away, dtype=float)[None, :]
        back = min(self.free_coverage, float(view.workspace.exit_distance(start[None], away)[0]))
        t, _ = self.predicted_contacts(view, away, np.array([back]))
        back = min(back, 0.5 * float(t[0])) if np.isfinite(t[0]) else back
        if back <= self.min_travel:
            return [], start
        start = start + back * away[0]
        return [MoveTo(start)], start

    def _best_spot(self, spots: FloatArray, n_walls: int, dist: FloatArray, ok: np.ndarray) -> int:
        """Index of the flagged place (``spots`` (K, 3), walls first) whose line settles the
        most flagged places per metre, among the ``ok`` ones: a touch there covers the flagged
        walls within ``coverage`` of it, a line there verifies the flagged free space within
        ``free_coverage`` of its end; the cost is ``dist`` (K,) [m] plus ``touch_cost``."""
        gap = np.linalg.norm(spots[:, None, :] - spots[None, :, :], axis=2)
        wall = np.arange(len(spots)) < n_walls
        same = wall[:, None] == wall[None, :]
        radius = np.where(wall, self.coverage, self.free_coverage)[:, None]
        settled = np.count_nonzero(same & (gap <= radius), axis=1)
        score = np.where(ok, settled / (dist + self.touch_cost), -np.inf)
        return int(np.argmax(score))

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
        if self.observe_sweep(outcome, view.map.n_points - (hit is not None)) and hit is None:
            # off the wall the slide followed (its last held point), or in the opening it
            # fell into: no wall there to keep the next lines off
            held = self._held[-1] if self._held and outcome.results[-1].held.size else None
            gave = outcome.results[-1].departure is not None
            self._last_touch = None if gave or held is None else held[-1]
            self._last_free, self._bumped = None, False
            return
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
        self.observe_look(None if hit is None else np.asarray(hit.touch.point), view)
        if self._cover_aim is not None and hit is not None:
            # a wall stood between the tip and the free space it went to verify: the map's
            # free space is wrong there (the touch itself says so), not a wall left unseen
            self._blocked.append(self._cover_aim)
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
