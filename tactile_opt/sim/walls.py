"""The wall as thin convex tiles near the probe's path (numpy only).

MuJoCo collides convex geoms only (a mesh becomes its convex hull), so a concave bore is
represented by many thin boxes whose inner faces lie on the tangent planes of the wall. Only
the probe tip collides with the walls, so tiles are needed only where the tip can go: within a
*corridor* of radius ``reach`` around the tip's planned path. The wall points are found
generically for any free space (primitives, perturbed walls, elliptic bores, CSG): the points of
a lattice around the path are projected onto every wall surface (Newton steps along its normal),
those on the boundary of the free space are kept (one side free, the other not), and one point
per lattice cell is used as a tile centre.

For a concave wall of radius ``R`` the tile plane lies beyond the true wall by at most
``d²/(2R)`` at distance ``d`` from the tile centre; with tile centres ``h`` apart the touched
tile is the nearest, so the faceting error is about ``h²/(2R)``: 0.03 mm for ``h = 2.5 mm``,
``R = 0.09 m``. At a convex edge (the ridge between two bores) a tile may protrude past the edge
into the free space by up to its half-width.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_points, as_positive, frozen
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry.frames import orthonormal_frame

__all__ = ["TileSet", "corridor_tiles", "quaternion_from_matrix"]

#: Newton steps projecting a lattice point onto a wall surface.
_PROJECTION_STEPS = 4
#: Offset [m] of the free-space test on either side of a projected point.
_SIDE_EPS = 2e-5


@dataclass(frozen=True, eq=False)
class TileSet:
    """Thin box tiles on the wall.

    Parameters
    ----------
    centers : (N, 3) ndarray
        Box centres [m] (half a thickness behind the wall point, inside the wall).
    rotations : (N, 3, 3) ndarray
        Box frames; column 2 is the wall normal pointing *into* the wall.
    wall_points : (N, 3) ndarray
        Points on the true wall where each tile's inner face is tangent [m].
    labels : tuple of str
        Label of the wall surface of each tile.
    half_size : float
        Half-width of the square tiles [m].
    half_thickness : float
        Half-thickness of the tiles [m].
    """

    centers: FloatArray  # (N, 3) [m]
    rotations: FloatArray  # (N, 3, 3)
    wall_points: FloatArray  # (N, 3) [m]
    labels: tuple[str, ...]
    half_size: float  # [m]
    half_thickness: float  # [m]

    def __post_init__(self) -> None:
        n = len(self.labels)
        for name, shape in (
            ("centers", (n, 3)),
            ("rotations", (n, 3, 3)),
            ("wall_points", (n, 3)),
        ):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != shape:
                raise InvalidInputError(f"TileSet {name} must have shape {shape}, got {arr.shape}")
            object.__setattr__(self, name, frozen(arr.copy()))

    def __len__(self) -> int:
        return len(self.labels)

    @property
    def normals(self) -> FloatArray:
        """Wall normals pointing into the wall, shape (N, 3)."""
        return self.rotations[:, :, 2]


def _surface_normal(surface: Any, p: FloatArray) -> FloatArray:
    n = np.asarray(surface._normal(p), dtype=float)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


def _frames(normals: FloatArray) -> FloatArray:
    out = np.empty((normals.shape[0], 3, 3))
    for i, n in enumerate(normals):
        u, v = orthonormal_frame(n)
        out[i] = np.column_stack([u, v, n])
    return out


def quaternion_from_matrix(r: FloatArray) -> FloatArray:
    """Unit quaternions ``(w, x, y, z)`` (MuJoCo's order, ``w >= 0``) of rotation matrices,
    shape (N, 4) from (N, 3, 3) (:class:`scipy.spatial.transform.Rotation`)."""
    from scipy.spatial.transform import Rotation

    r = np.asarray(r, dtype=float).reshape(-1, 3, 3)
    q = Rotation.from_matrix(r).as_quat()[:, [3, 0, 1, 2]]  # scipy's order is (x, y, z, w)
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def _segment_distance(points: FloatArray, path: FloatArray) -> FloatArray:
    """Distance of points to a polyline, shape (N,) (exact; a loop over the segments)."""
    best = np.full(points.shape[0], np.inf)
    for a, b in itertools.pairwise(path):
        ab = b - a
        den = float(ab @ ab)
        t = np.clip(((points - a) @ ab) / den, 0.0, 1.0) if den > 0 else np.zeros(len(points))
        best = np.minimum(best, np.linalg.norm(points - (a + t[:, None] * ab), axis=1))
    return best


def _near_polyline(points: FloatArray, path: FloatArray, radius: float) -> np.ndarray:
    """Mask of points within ``radius`` of a polyline (and perhaps up to ``radius / 16``
    beyond it), shape (N,).

    The polyline is resampled every ``δ = radius / 8`` and searched with a k-d tree: a point
    within ``radius`` of the polyline is within ``radius + δ/2`` of a sample, so the mask is a
    superset of the exact one (:func:`_segment_distance`) by at most ``δ/2``: a few more wall
    tiles at the edge of the corridor, at a fraction of the cost.
    """
    from scipy.spatial import cKDTree

    if points.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    delta = radius / 8.0
    seg = np.diff(path, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    dense = [path[:1]]
    for a, v, ell in zip(path[:-1], seg, lengths, strict=True):
        n = max(1, int(np.ceil(ell / delta)))
        dense.append(a + np.linspace(0.0, 1.0, n + 1)[1:, None] * v)
    dist, _ = cKDTree(np.vstack(dense)).query(points, distance_upper_bound=radius + 0.5 * delta)
    return np.isfinite(dist)


def corridor_tiles(
    solid: Any,
    wall_labels: tuple[str, ...] | None,
    path: ArrayLike,
    *,
    reach: float = 0.015,
    spacing: float = 0.0025,
    half_thickness: float = 0.002,
) -> TileSet:
    """Tiles covering the wall within ``reach`` of a tip-centre path.

    Parameters
    ----------
    solid : Solid
        The free space (:attr:`Environment.solid`); each leaf's ``surface`` must offer
        ``_signed_distance`` and ``_normal`` (primitives and perturbed surfaces do).
    wall_labels : tuple of str or None
        Leaves that are physical walls (default: all).
    path : (K, 3) array_like
        Polyline of the planned tip-centre path [m], K >= 1.
    reach : float
        Corridor radius [m]: tip radius plus a margin for tracking error.
    spacing : float
        Lattice spacing = tile pitch ``h`` [m]; tiles are squares of half-width ``h``.
    half_thickness : float
        Half-thickness of the boxes [m].

    Returns
    -------
    TileSet
        Possibly empty.
    """
    pts = as_points(path, "path")
    reach = as_positive(reach, "reach")
    h = as_positive(spacing, "spacing")
    lo = pts.min(axis=0) - reach - h
    hi = pts.max(axis=0) + reach + h
    axes = [np.arange(lo[i], hi[i] + h, h) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    grid = grid[_near_polyline(grid, pts, reach + h)]
    centers, rots, walls, labels = [], [], [], []
    for lf in solid.leaves:
        if wall_labels is not None and lf.label not in wall_labels:
            continue
        surf = lf.surface
        p = grid.copy()
        sd = np.asarray(surf._signed_distance(p))
        near = np.abs(sd) <= h
        p = p[near]
        for _ in range(_PROJECTION_STEPS):
            p = p - np.asarray(surf._signed_distance(p))[:, None] * _surface_normal(surf, p)
        if p.shape[0] == 0:
            continue
        p = p[_near_polyline(p, pts, reach)]
        if p.shape[0] == 0:
            continue
        # one point per lattice cell
        cell = np.floor((p - lo) / h).astype(np.int64)
        _, first = np.unique(cell, axis=0, return_index=True)
        p = p[np.sort(first)]
        n = _surface_normal(surf, p)
        plus = np.asarray(solid.contains(p + _SIDE_EPS * n), dtype=bool)
        minus = np.asarray(solid.contains(p - _SIDE_EPS * n), dtype=bool)
        on_wall = plus != minus
        p, n, plus = p[on_wall], n[on_wall], plus[on_wall]
        into_wall = np.where(plus[:, None], -n, n)  # the side that is not free
        centers.append(p + half_thickness * into_wall)
        rots.append(_frames(into_wall))
        walls.append(p)
        labels += [lf.label] * p.shape[0]
    if not labels:
        empty = np.zeros((0, 3))
        return TileSet(empty, np.zeros((0, 3, 3)), empty, (), h, half_thickness)
    return TileSet(
        np.vstack(centers), np.concatenate(rots), np.vstack(walls), tuple(labels), h,
        half_thickness,
    )  # fmt: skip
