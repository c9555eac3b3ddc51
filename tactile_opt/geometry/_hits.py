"""Results of CSG casting: the first boundary crossings of a batch of rays or arcs (numpy only).

Re-exported by :mod:`tactile_opt.geometry.csg`, where they are produced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray

__all__ = ["ArcHits", "RayHits"]


def _readonly(*arrays: np.ndarray) -> None:
    for arr in arrays:
        arr.setflags(write=False)


@dataclass(frozen=True)
class RayHits:
    """First boundary crossings of a batch of rays (read-only arrays).

    Attributes
    ----------
    hit : (N,) bool ndarray
        Whether the ray crossed the boundary within ``(0, max_distance]``.
    t : (N,) ndarray
        Distance along the ray [m]; ``inf`` where there is no hit.
    points : (N, 3) ndarray
        Crossing points [m]; NaN where there is no hit.
    normals : (N, 3) ndarray
        Outward unit normal *of the solid* at the crossing (leaving the solid from inside,
        ``normal · direction >= 0``); NaN where there is no hit.
    leaf_index : (N,) int ndarray
        Index into :attr:`Solid.leaves` of the leaf whose wall was crossed, -1 where none.
    labels : (N,) object ndarray
        That leaf's label, ``None`` where there is no hit.
    """

    hit: np.ndarray
    t: FloatArray
    points: FloatArray
    normals: FloatArray
    leaf_index: np.ndarray
    labels: np.ndarray

    def __post_init__(self) -> None:
        _readonly(self.hit, self.t, self.points, self.normals, self.leaf_index, self.labels)

    def __len__(self) -> int:
        return int(self.hit.shape[0])


@dataclass(frozen=True)
class ArcHits:
    """First boundary crossings of a batch of circular arcs (read-only arrays).

    The fields are those of :class:`RayHits` with ``angle`` (N,) [rad] (``inf`` where there is
    no hit) instead of ``t``, plus ``arc_length`` (N,) [m] ``= angle · radius`` and ``radius``
    (N,) [m], the distance of each start point from its rotation axis.
    """

    hit: np.ndarray
    angle: FloatArray
    arc_length: FloatArray
    radius: FloatArray
    points: FloatArray
    normals: FloatArray
    leaf_index: np.ndarray
    labels: np.ndarray

    def __post_init__(self) -> None:
        _readonly(
            self.hit,
            self.angle,
            self.arc_length,
            self.radius,
            self.points,
            self.normals,
            self.leaf_index,
            self.labels,
        )

    def __len__(self) -> int:
        return int(self.hit.shape[0])
