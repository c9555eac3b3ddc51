"""The map is the wall: fitted tip-centre surfaces offset by the probe's tip radius.

A ball tip of radius ``r`` reports its *centre*; the fitted primitives therefore describe the
surface the centre runs on, ``r`` inside the free space. The wall lies ``r`` beyond it, on the
side away from the free space. Each kind's offset comes from the kind registry
(:meth:`tactile_opt.kinds.PrimitiveKind.offset`, which grows the primitive's solid by
``delta``): a bore touched from inside (free space in its solid) is grown, ``delta = +r``; a
surface touched from outside (a sphere bulging into the free space) is shrunk, ``delta = -r``.

Which side is free is read from the touches, never from the truth:

* with the approach directions of the touches (unit direction of travel at contact), the probe
  moved from the free side towards the wall, so ``sign(approach · ∇d) > 0`` says the free side
  is the primitive's solid (majority over its touches);
* without them, from a free reference point: the side it lies on. By default a curved surface
  is taken as a bore touched from inside (the centroid of its own touches) and a plane is
  seen from the centroid of the other touches.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import InvalidInputError

if TYPE_CHECKING:
    from tactile_opt.geometry import Primitive
    from tactile_opt.segmentation.mapped import MappedPrimitive

__all__ = ["WallMap", "free_side", "wall_points", "wall_primitive"]


def free_side(
    primitive: Primitive,
    points: FloatArray,
    *,
    approach: FloatArray | None = None,
    reference: FloatArray | None = None,
) -> int:
    """+1 if the free space lies in the solid of ``primitive`` (a bore touched from inside),
    -1 if outside (a bulge touched from outside).

    Parameters
    ----------
    primitive : Primitive
        The fitted tip-centre surface.
    points : (k, 3) ndarray
        Its supporting touches [m].
    approach : (k, 3) ndarray, optional
        Unit directions of travel at those touches (rows of NaN: unknown).
    reference : (3,) ndarray, optional
        A point known to be free (used when no approach direction is known).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if approach is not None and len(pts):
        app = np.asarray(approach, dtype=float).reshape(-1, 3)
        if app.shape != pts.shape:
            raise InvalidInputError(
                f"approach must have the shape of points {pts.shape}, got {app.shape}"
            )
        ok = np.all(np.isfinite(app), axis=1)
        if np.any(ok):
            dots = np.einsum("ij,ij->i", app[ok], primitive.normal_at(pts[ok]))
            return 1 if float(np.sum(np.sign(dots))) >= 0.0 else -1
    if reference is not None:
        d = float(np.asarray(primitive.signed_distance(np.asarray(reference, float))).ravel()[0])
        return 1 if d <= 0.0 else -1
    return 1


def wall_primitive(primitive: Primitive, side: int, tip_radius: float) -> Primitive:
    """The wall behind the tip-centre surface ``primitive``: its solid grown by ``side · r``
    (the kind registry's offset; ``side`` from :func:`free_side`)."""
    from tactile_opt.kinds import kind_of

    r = float(tip_radius)
    if not np.isfinite(r) or r < 0.0:
        raise InvalidInputError(f"tip_radius must be finite and >= 0, got {tip_radius!r}")
    if side not in (1, -1):
        raise InvalidInputError(f"side must be +1 or -1, got {side!r}")
    if r == 0.0:
        return primitive
    return kind_of(primitive).offset(primitive, side * r)


def wall_points(
    primitive: Primitive, points: FloatArray, side: int, tip_radius: float
) -> FloatArray:
    """The wall contacts behind tip-centre ``points`` of ``primitive``: each moved by the tip
    radius along the surface normal, away from the free space; shape (k, 3) [m]."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if tip_radius == 0.0 or not len(pts):
        return pts
    return pts + side * float(tip_radius) * primitive.normal_at(pts)


@dataclass(frozen=True, eq=False)
class WallMap:
    """A map's wall view, read by the oracle (:func:`~tactile_opt.segmentation.oracle_status`)
    like the map itself: primitives offset to the wall, their touches moved onto it.

    Parameters
    ----------
    source : MapState or Segmentation
        The tip-centre map.
    tip_radius : float
        Radius of the ball tip [m].
    sides : dict of int to int
        :func:`free_side` of each primitive id.
    """

    source: Any
    tip_radius: float
    sides: dict[int, int]

    @classmethod
    def of(
        cls,
        source: Any,
        tip_radius: float,
        *,
        approach: FloatArray | None = None,
        reference: FloatArray | None = None,
    ) -> WallMap:
        """The wall view of ``source``, each primitive's free side read from ``approach``
        (``(n_points, 3)``, aligned with ``source.points``) or ``reference``."""
        pts = np.asarray(source.points, dtype=float).reshape(-1, 3)
        app = None if approach is None else np.asarray(approach, dtype=float).reshape(-1, 3)
        sides = {}
        for mp in source.primitives:
            idx = np.asarray(mp.indices, dtype=int)
            ref = reference if reference is not None else _reference(mp.kind, pts, idx)
            sides[mp.id] = free_side(
                mp.primitive, pts[idx], approach=None if app is None else app[idx], reference=ref
            )
        return cls(source, float(tip_radius), sides)

    @property
    def sigma(self) -> float:
        return float(self.source.sigma)

    @property
    def min_support(self) -> int:
        return int(self.source.min_support)

    @property
    def assignment(self) -> np.ndarray:
        return np.asarray(self.source.assignment)

    @property
    def points(self) -> FloatArray:
        """Every touch moved onto the wall of its primitive (unassigned ones stay)."""
        pts = np.array(self.source.points, dtype=float).reshape(-1, 3)
        for mp in self.source.primitives:
            idx = np.asarray(mp.indices, dtype=int)
            pts[idx] = wall_points(mp.primitive, pts[idx], self.sides[mp.id], self.tip_radius)
        return pts

    @property
    def primitives(self) -> tuple[MappedPrimitive, ...]:
        """The mapped primitives with their wall surfaces (covariances unchanged: an offset
        shifts a dimension by a constant)."""
        import dataclasses

        return tuple(
            dataclasses.replace(
                mp,
                primitive=wall_primitive(mp.primitive, self.sides[mp.id], self.tip_radius),
            )
            for mp in self.source.primitives
        )


def _reference(kind: str, points: FloatArray, indices: Sequence[int]) -> FloatArray | None:
    """A free point for a primitive without approach directions: for a curved surface the
    centroid of its own touches (a bore seen from inside), for a plane the centroid of the
    other touches (else of all of them)."""
    idx = np.asarray(indices, dtype=int)
    if kind != "plane" and len(idx):
        return points[idx].mean(axis=0)
    mask = np.ones(len(points), dtype=bool)
    mask[idx] = False
    rest = points[mask] if np.count_nonzero(mask) >= 3 else points
    return rest.mean(axis=0) if len(rest) else None
