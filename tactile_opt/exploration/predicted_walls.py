"""Predicted contacts come only from the map: rays are cast against the map's current primitives
(:func:`~.information.first_exits`), never against the environment. A primitive is an infinite
surface but a wall is not, so the prediction is trimmed by what the run has seen:

* *free sides* come from the touches (the side each supporting touch was approached from);
* *unions* (:meth:`PredictedWalls.unions`): two primitives each of whose touches lie well
  inside the other's rock side are bores that meet — the free space is their union, and
  neither is predicted inside the other's free side (the lateral bore's cylinder where it
  passes through the main bore, the main bore's where the lateral leaves it);
* *sections* (:meth:`PredictedWalls.sections`): where the map has joined a cylinder to a cone
  or a torus (a reducer's edge, an elbow's tangent end), each is a wall on its own side of
  the seam plane only — the bend's torus is no wall where the leg goes on, nor the leg's
  cylinder inside the bend;
* a touch overrules a union: next to a primitive's own touch (within ``min_separation``) it is
  predicted whatever the union says (a tee's branch cylinder reaches through the run's far
  wall, where the tip has touched it);
* *misses* (:meth:`PredictedWalls.holes`): a line aimed at a primitive's predicted contact
  that touched nothing, or touched off that primitive's surface, leaves a hole of radius
  ``miss_radius`` there, so a wrong prediction (a plane fitted to a curved patch) is not
  chased twice.

The model is a mixin of :class:`~tactile_opt.exploration.info_gain.InfoGainSearch`: it reads the
strategy's options (``miss_radius``, ``union_margin``, ``free_coverage``) and its record of
visited positions, touch approach directions, misses and travelled path.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.exploration.strategy import View
from tactile_opt.segmentation.joints import seam_plane
from tactile_opt.segmentation.relations import related_by

__all__ = ["PredictedWalls", "fibonacci_directions", "touch_free_sides"]

#: Step back along a touch's approach to a point in free space (also the completeness rays'
#: look-ahead from a wall) [m].
_FREE_STEP = 0.01
#: Samples along a line at which :meth:`PredictedWalls.unverified_length` checks the path.
_FREE_SAMPLES = 25
#: Touches (at least, and as a fraction of a primitive's) deep in another's rock side that
#: join two primitives by a union of free spaces.
_UNION_SUPPORT = 3
_UNION_FRACTION = 0.25
#: Relations that join a cylinder to a fitting's other piece at a seam plane.
_SEAM_RELATIONS = frozenset(
    {"elbow", "reducer", "eccentric-reducer", "cylinder-tangent-torus", "cylinder-coaxial-cone"}
)


def touch_free_sides(
    view: View, free_at: dict[int, FloatArray], fallback: FloatArray
) -> list[float]:
    """Sign (±1) of each map primitive's signed distance on its free side: the median sign
    ``_FREE_STEP`` back along the free direction ``free_at[i]`` (unit, (3,)) of each of its
    supporting touches ``i``; at the ``fallback`` positions (P, 3) for a primitive without
    such touches. -1 when there is nothing to go by."""
    pts = view.map.points
    out = []
    for mp in view.map.primitives:
        idx = [int(i) for i in mp.indices if int(i) in free_at]
        probe = pts[idx] + _FREE_STEP * np.asarray([free_at[i] for i in idx]) if idx else fallback
        s = float(np.median(np.sign(mp.primitive.signed_distance(probe))))
        out.append(1.0 if s > 0 else -1.0)
    return out


def fibonacci_directions(m: int) -> FloatArray:
    """``m`` near-uniform unit vectors on the sphere (the golden-angle spiral), shape (m, 3)."""
    i = np.arange(m) + 0.5
    z = 1.0 - 2.0 * i / m
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


class PredictedWalls:
    """Where the map predicts walls: free sides, unions and misses (module docstring)."""

    miss_radius: float
    union_margin: float
    free_coverage: float
    visited: list[FloatArray]
    _free_at: dict[int, FloatArray]
    _travelled: list[FloatArray]
    _missed: dict[int, list[FloatArray]]
    _holes: tuple[tuple, list[Any]] | None
    _tree: tuple[int, Any] | None
    _touch_trees: tuple[tuple, list[Any]] | None = None
    min_separation: float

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
        pos = np.asarray([*self.visited, view.position]).reshape(-1, 3)
        return touch_free_sides(view, self._free_at if from_touches else {}, pos)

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
                int(
                    np.count_nonzero(
                        side * mp.primitive.signed_distance(pts[list(other.indices)])
                        < -self.union_margin
                    )
                )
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

    def touch_trees(self, view: View) -> list[Any]:
        """Per map primitive, a k-d tree of its supporting touches (None without any): a
        union never voids a primitive next to its own touch (:func:`~.information.first_exits`,
        within ``min_separation``)."""
        from scipy.spatial import cKDTree

        pts = view.map.points
        key = tuple((m.id, hash(tuple(m.indices))) for m in view.map.primitives)
        if self._touch_trees is None or self._touch_trees[0] != key:
            trees = [cKDTree(pts[list(m.indices)]) if m.n_points else None
                     for m in view.map.primitives]
            self._touch_trees = (key, trees)
        return self._touch_trees[1]

    @staticmethod
    def sections(view: View) -> list[list[tuple[FloatArray, FloatArray]]]:
        """Per map primitive, the half-spaces ``(point (3,), normal (3,))`` it is a wall in
        (``(x − point)·normal >= 0``): one per seam with a piece of the same fitting.

        A cylinder related to a cone (``cylinder-coaxial-cone``, ``reducer``) or a torus
        (``cylinder-tangent-torus``, ``elbow``) meets it at a seam plane
        (:func:`~tactile_opt.segmentation.joints.seam_plane`). The cylinder is a wall on the
        side of its own touches, the other piece on the other side: the fitted surfaces are
        infinite, the fitting's pieces are not, and an elbow's torus predicted past its seam
        is where the leg's straight wall really is.
        """
        prims = view.map.primitives
        out: list[list[tuple[FloatArray, FloatArray]]] = [[] for _ in prims]
        pts = view.map.points
        for i, j in itertools.permutations(range(len(prims)), 2):
            cyl, other = prims[i], prims[j]
            if cyl.kind != "cylinder" or other.kind not in ("cone", "torus"):
                continue
            if not related_by(cyl, other) & _SEAM_RELATIONS:
                continue
            point, normal = seam_plane(cyl.primitive, other.primitive)
            own = (pts[list(cyl.indices)] - point) @ normal
            far = (pts[list(other.indices)] - point) @ normal
            if len(own) and len(far) and float(np.mean(own)) < float(np.mean(far)):
                normal = -normal
            out[i].append((point, normal))
            out[j].append((point, -normal))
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

    @staticmethod
    def off_map(view: View, point: FloatArray) -> bool:
        """Whether no map primitive's *surface* passes within the noise gate of ``point``.

        Unlike the map's own gate this ignores the proximity to a primitive's support: a touch
        on a known surface far from its other touches is not a new wall.
        """
        lim = view.map.gate * view.map.sigma * np.sqrt(2.0)
        p = np.asarray(point, dtype=float)[None, :]
        return all(abs(float(m.primitive.signed_distance(p)[0])) > lim for m in view.map.primitives)
