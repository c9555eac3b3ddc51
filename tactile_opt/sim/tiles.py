"""The pool of wall tiles of a MuJoCo arm model: parked, placed along a path's corridor, and
activated near the tip (physics culling by the simulator, never information for the robot).

Only the placed tiles near the tip collide (the set is renewed as the tip moves), so a physics
step costs what a step of a few tiles does.
"""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.sim.mjcf import ModelOptions, parked_positions
from tactile_opt.sim.walls import corridor_tiles, quaternion_from_matrix

__all__ = ["ACTIVE_EVERY", "ACTIVE_RADIUS", "TilePool"]

_log = logging.getLogger(__name__)

#: Tiles within this distance [m] of the tip's reach collide; the set is renewed every
#: ``ACTIVE_EVERY`` control ticks or when the tip has moved ``ACTIVE_RADIUS / 2``.
ACTIVE_RADIUS = 0.01
ACTIVE_EVERY = 10


class TilePool:
    """The ``options.n_tiles`` tile geoms ``tile0 …`` of ``model``.

    Attributes
    ----------
    labels : tuple of str
        Wall label of each placed tile (the first ``len(labels)`` geoms).
    normals, centers : (P, 3) ndarray
        Unit normal (into the free space) and centre [m] of each placed tile.
    """

    def __init__(self, model: Any, options: ModelOptions, tip_radius: float) -> None:
        self.model = model
        self.options = options
        self.tip_radius = tip_radius
        self.ids = np.array([model.geom(f"tile{i}").id for i in range(options.n_tiles)])
        self._parked = parked_positions(options.n_tiles)
        model.geom_sameframe[self.ids] = 0  # poses are set at run time
        self.labels: tuple[str, ...] = ()
        self.normals = np.zeros((0, 3))
        self.centers = np.zeros((0, 3))

    def park(self) -> None:
        """Move every tile out of the way, out of the broad phase."""
        m = self.model
        m.geom_pos[self.ids] = self._parked
        m.geom_quat[self.ids] = (0.0, 1.0, 0.0, 0.0)
        m.geom_conaffinity[self.ids] = 0  # parked tiles leave the broad phase
        self.labels = ()
        self.normals = np.zeros((0, 3))
        self.centers = np.zeros((0, 3))

    def activate(self, x: FloatArray) -> None:
        """Let only the placed tiles within ``ACTIVE_RADIUS`` (plus the tip and a tile's
        reach) of the true tip position ``x`` collide: the others stay placed but leave the
        broad phase."""
        n = len(self.labels)
        if n == 0:
            return
        h, th = self.options.tile_half_size, self.options.tile_half_thickness
        reach = self.tip_radius + math.sqrt(2.0 * h * h + th * th) + ACTIVE_RADIUS
        dist2 = np.einsum("ij,ij->i", self.centers - x, self.centers - x)
        self.model.geom_conaffinity[self.ids[:n]] = dist2 <= reach * reach

    def place(
        self, solid: Any, walls: tuple[str, ...], path_points: FloatArray, focus: FloatArray,
        reach: float,
    ) -> int:  # fmt: skip
        """Place tiles on the walls of ``solid`` within ``reach`` of the polyline
        ``path_points`` (the nearest ``focus`` when the pool is short); returns how many."""
        tiles = corridor_tiles(
            solid,
            walls,
            path_points,
            reach=reach,
            spacing=self.options.tile_half_size,
            half_thickness=self.options.tile_half_thickness,
        )
        n = len(tiles)
        order = np.arange(n)
        pool = self.options.n_tiles
        if n > pool:
            _log.warning("corridor needs %d tiles, pool has %d: keeping the nearest", n, pool)
            order = np.argsort(np.linalg.norm(tiles.wall_points - focus, axis=1))[:pool]
        self.park()
        ids = self.ids[: order.size]
        self.model.geom_pos[ids] = tiles.centers[order]
        self.model.geom_quat[ids] = quaternion_from_matrix(tiles.rotations[order])
        self.model.geom_conaffinity[ids] = 1
        self.labels = tuple(tiles.labels[i] for i in order)
        self.normals = tiles.normals[order]
        self.centers = np.asarray(tiles.centers[order])
        return int(order.size)

    def wall_of(self, geom: int) -> tuple[str, FloatArray] | None:
        """Label and normal of the placed tile of geom id ``geom`` (None: not a placed tile)."""
        k = int(np.searchsorted(self.ids, geom))
        if k < len(self.labels):
            return self.labels[k], self.normals[k]
        return None
