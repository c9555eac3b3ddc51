"""Uniform Surface Density (USD): probing an equilateral-triangle lattice on a surface.

Dispersion (the radius of the largest empty ball) on a surface is smallest for points on a
lattice of equilateral triangles (Mazzini et al. 2009, Sec. II-B). The robot builds it without
knowing the surface: every point equidistant from two probed points ``P_i, P_j`` lies on the
circle of centre ``M = (P_i + P_j) / 2`` and radius ``h = (√3 / 2) |P_j - P_i|`` in their
bisector plane, so the tip is put on that circle on the free side of the wall and *rotated
about the line P_i P_j* until it touches: the contact is the third vertex of an equilateral
triangle on the unknown surface.

The lattice keeps a frontier of edges with one triangle, explored breadth first from the seed
(a roughly hexagonal patch grows around it). An edge whose predicted new vertex falls within
``closure × spacing`` of an existing vertex closes the lattice there and is not probed. It is
bootstrapped from one touch ``A``: the tip is put ``spacing`` back along the approach and swung
on the circle of radius ``spacing`` about ``A`` until it touches ``B``; then ``(A, B)`` is the
first edge.

The lattice only sees measured points and the tip's own motions (never ground truth).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import InvalidInputError
from tactile_opt.exploration.motions import Arc, Motion, MoveTo
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.probing.workspace import Workspace

__all__ = ["UsdLattice"]

_SQRT3_2 = math.sqrt(3.0) / 2.0


def _unit(v: FloatArray) -> FloatArray | None:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-12 else None


@dataclass
class _Pending:
    kind: str  # "second" | "edge"
    i: int = -1
    j: int = -1
    k: int = -1  # opposite vertex (-1: none)
    free: FloatArray = field(default_factory=lambda: np.zeros(3))


class UsdLattice:
    """The USD lattice grown on one surface from a seed touch (mutable; owned by a strategy).

    Parameters
    ----------
    spacing : float
        Lattice edge length [m].
    seed_point : (3,) ndarray
        The measured seed touch [m].
    seed_free : (3,) ndarray
        Unit direction from the seed towards the free space (the reverse of the approach).
    rng : numpy.random.Generator
        Chooses the bootstrap swing plane and the side of the first edge.
    closure : float
        Fraction of ``spacing`` within which a predicted vertex counts as already probed.
    arc_lead : float
        Angle [rad] of every swing that is replaced by the straight move to its start: the
        tip starts ``arc_lead`` down the circle instead of at its top (on a flat wall the
        contact is 90° down). 0 (default): the paper's full swing; a lead shortens the path by
        about two thirds of ``h·arc_lead`` per vertex (measured on a flat wall: the straight
        move to the lowered start is itself longer) and still finds walls curved towards the
        tip by less than ``90° − arc_lead``.
    max_vertices : int
        Stop growing after this many vertices.
    """

    def __init__(
        self,
        spacing: float,
        seed_point: FloatArray,
        seed_free: FloatArray,
        rng: np.random.Generator,
        *,
        closure: float = 0.5,
        max_vertices: int = 400,
        arc_lead: float = 0.0,
        bootstrap_attempts: int = 4,
    ) -> None:
        self.spacing = float(spacing)
        self.rng = rng
        self.closure = float(closure)
        self.max_vertices = int(max_vertices)
        self.arc_lead = float(arc_lead)
        if not (0.0 <= self.arc_lead < 0.5 * math.pi):
            raise InvalidInputError(f"arc_lead must be in [0, pi/2), got {arc_lead!r}")
        self.points: list[FloatArray] = [np.asarray(seed_point, dtype=float)]
        self.free: list[FloatArray] = [np.asarray(seed_free, dtype=float)]
        self.map_index: list[int | None] = [None]
        self.frontier: deque[tuple[int, int, int]] = deque()
        self._attempts_left = bootstrap_attempts
        self._pending: _Pending | None = None
        self.failed_edges = 0

    # -- state -------------------------------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        """Number of lattice vertices (the seed included)."""
        return len(self.points)

    @property
    def exhausted(self) -> bool:
        """Whether nothing is left to probe."""
        if self.n_vertices >= self.max_vertices:
            return True
        if self.n_vertices == 1:
            return self._attempts_left <= 0
        if self.n_vertices == 2:
            return self._attempts_left <= 0
        return not self.frontier

    def set_seed_index(self, index: int | None) -> None:
        """Record the map index of the seed touch."""
        self.map_index[0] = index

    # -- planning ----------------------------------------------------------------------------
    def next_path(self, workspace: Workspace | None = None) -> list[Motion] | None:
        """The motions probing the next lattice vertex, or None when exhausted.

        With ``workspace``, edges whose arc would start outside it are skipped (counted as
        failed) instead of being tried.
        """
        while not self.exhausted:
            if self.n_vertices == 1:
                plan = self._plan_second()
            elif self.n_vertices == 2 and not self.frontier:
                # the first edge: one side now, the other side later from the frontier
                self._attempts_left -= 1
                plan = self._plan_edge(0, 1, -1)
            else:
                i, j, k = self.frontier.popleft()
                if self._closed(i, j, k):
                    continue
                plan = self._plan_edge(i, j, k)
            if plan is None:
                continue
            start = plan[0].target  # type: ignore[union-attr]
            if workspace is not None and not workspace.contains(start[None, :])[0]:
                self._pending = None
                self.failed_edges += 1
                continue
            return plan
        return None

    def _plan_second(self) -> list[Motion]:
        self._attempts_left -= 1
        a, f = self.points[0], self.free[0]
        u, v = orthonormal_frame(f)
        phi = self.rng.uniform(0.0, 2.0 * math.pi)
        w = math.cos(phi) * u + math.sin(phi) * v  # swing axis, tangent to the wall
        start = a + self.spacing * self._lead(f, w)
        self._pending = _Pending("second", free=f)
        return [MoveTo(start), Arc(a, w, math.pi - self.arc_lead)]

    def _lead(self, f: FloatArray, axis: FloatArray) -> FloatArray:
        """The unit start direction ``arc_lead`` down the swing about ``axis`` from ``f``."""
        if self.arc_lead == 0.0:
            return f
        return math.cos(self.arc_lead) * f + math.sin(self.arc_lead) * np.cross(axis, f)

    def _edge_geometry(
        self, i: int, j: int, k: int
    ) -> tuple[FloatArray, FloatArray, float, FloatArray, FloatArray | None]:
        pi, pj = self.points[i], self.points[j]
        a = _unit(pj - pi)
        length = float(np.clip(np.linalg.norm(pj - pi), 0.5 * self.spacing, 2.0 * self.spacing))
        mid = 0.5 * (pi + pj)
        h = _SQRT3_2 * length
        hint = self.free[i] + self.free[j]
        if k >= 0:
            n = _unit(np.cross(pj - pi, self.points[k] - pi))
            if n is not None:
                hint = n if float(n @ hint) >= 0 else -n
        f = _unit(hint - float(hint @ a) * a) if a is not None else None
        away = None
        if k >= 0 and a is not None:
            rel = self.points[k] - mid
            away = _unit(rel - float(rel @ a) * a)
        return mid, a, h, f, away  # type: ignore[return-value]

    def _closed(self, i: int, j: int, k: int) -> bool:
        mid, a, h, f, away = self._edge_geometry(i, j, k)
        if a is None or f is None or away is None:
            return False
        predicted = mid - h * away
        pts = np.asarray(self.points)
        d = np.linalg.norm(pts - predicted, axis=1)
        d[[i, j]] = np.inf
        return bool(d.min() < self.closure * self.spacing)

    def _plan_edge(self, i: int, j: int, k: int) -> list[Motion] | None:
        mid, a, h, f, away = self._edge_geometry(i, j, k)
        if a is None or f is None:
            self.failed_edges += 1
            return None
        axis = a
        if away is not None:
            if float(np.cross(a, f) @ (-away)) < 0:
                axis = -a
        elif self.rng.uniform() < 0.5:
            axis = -a
        start = mid + h * self._lead(f, axis)
        self._pending = _Pending("edge", i=i, j=j, k=k, free=f)
        return [MoveTo(start), Arc(mid, axis, math.pi - self.arc_lead)]

    # -- learning ----------------------------------------------------------------------------
    def observe(self, point: FloatArray | None, via_arc: bool, map_index: int | None) -> None:
        """Tell the lattice where its last path touched.

        Parameters
        ----------
        point : (3,) ndarray or None
            The measured touch, or None if the path touched nothing.
        via_arc : bool
            Whether the touch happened on the lattice arc (a touch during the free move to the
            arc's start is not a lattice vertex).
        map_index : int or None
            The touch's index in the map.
        """
        pending, self._pending = self._pending, None
        if pending is None:
            return
        if point is None or not via_arc:
            self.failed_edges += 1
            return
        p = np.asarray(point, dtype=float)
        if pending.kind == "second":
            if np.linalg.norm(p - self.points[0]) < self.closure * self.spacing:
                self.failed_edges += 1
                return
            self._add_vertex(p, pending.free, map_index)
            return
        i, j, k = pending.i, pending.j, pending.k
        pts = np.asarray(self.points)
        d = np.linalg.norm(pts - p, axis=1)
        d[[i, j]] = np.inf
        if d.min() < self.closure * self.spacing:
            return  # the lattice closes here
        n = _unit(np.cross(self.points[j] - self.points[i], p - self.points[i]))
        free = pending.free if n is None else (n if float(n @ pending.free) >= 0 else -n)
        new = self._add_vertex(p, free, map_index)
        if k < 0:
            # first triangle: the other side of the first edge is still open
            self.frontier.append((i, j, new))
        self.frontier.append((i, new, j))
        self.frontier.append((new, j, i))

    def _add_vertex(self, p: FloatArray, free: FloatArray, map_index: int | None) -> int:
        self.points.append(p)
        self.free.append(np.asarray(free, dtype=float))
        self.map_index.append(map_index)
        return len(self.points) - 1
