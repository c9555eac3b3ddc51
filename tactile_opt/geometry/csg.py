"""Constructive solid geometry over the primitives, with exact ray and arc casting (numpy only).

A :class:`Solid` is a boolean tree whose leaves are primitive solids ``{x : f(x) < 0}`` (or a
perturbed wall's, see :mod:`tactile_opt.geometry.perturbation`). Membership is exact: it is the
boolean combination of the leaves' signs. The signed distance is the usual min/max composition

* ``union``: ``min_i f_i``, ``intersection``: ``max_i f_i``,
* ``difference(a, b)``: ``max(f_a, -f_b)``, ``complement(a)``: ``-f_a``,

which is exact away from edges (where it is a bound on the true distance).

Casting
-------
:meth:`Solid.cast_rays` and :meth:`Solid.cast_arcs` return the *first* crossing of the solid's
boundary along the path, with parameter in ``(0, max]``. They never march the approximate
distance: every leaf's exact crossings along the path (closed form or refined polynomial roots;
bracketed and refined roots for perturbed walls) are merged in order, each leaf's membership is
evaluated once inside each of its own crossing intervals, and the boolean tree is evaluated on
every merged interval (vectorised over the rays). The hit is the first merged crossing at which
the membership of the whole solid changes. Consequences:

* a tangent touch of a leaf (a double root) changes nothing and is not a hit;
* a crossing of a leaf that does not change the solid (e.g. a lateral bore's wall inside the
  main bore of a union) is skipped;
* coincident crossings never make a wall: intervals thinner than ``tol`` (about 1 nm for
  metre-sized geometry, see :mod:`tactile_opt.geometry._events` for the exact rule) are merged
  before any wall is reported, so the shared face of two pieces of a union (``pipe & cut``
  next to ``cone & ~cut``) is never touched;
* a start point is classified by the membership just after it, past any crossing within
  ``tol`` of it: a start on (or within ``tol`` of) the boundary counts as on the side the path
  enters; crossings at ``s <= 0`` are never reported. The probe always starts strictly inside
  the free space.

Examples
--------
>>> from tactile_opt.geometry import Cylinder, Plane
>>> bore = leaf(Cylinder([0, 0, 0], [0, 0, 1], 0.1), "bore")
>>> top = leaf(Plane([0, 0, 1], [0, 0, 1]), "top")
>>> hits = intersection(bore, top).cast_rays([[0, 0, 0]], [[1, 0, 0]])
>>> round(float(hits.t[0]), 12), hits.labels[0]
(0.1, 'bore')
"""

from __future__ import annotations

import abc
import functools
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_directions, as_points
from tactile_opt.errors import DegenerateError, InvalidInputError, UnknownNameError
from tactile_opt.geometry._events import first_crossing, subpath, surface_scale
from tactile_opt.geometry._hits import ArcHits, RayHits
from tactile_opt.geometry._paths import ArcBundle, RayBundle
from tactile_opt.geometry.primitive import Primitive

__all__ = [
    "ArcHits",
    "Complement",
    "Difference",
    "Intersection",
    "Leaf",
    "RayHits",
    "Solid",
    "Union",
    "complement",
    "difference",
    "intersection",
    "leaf",
    "union",
]

#: Arc starts closer than this to the rotation axis [m] have no well-defined circle.
MIN_ARC_RADIUS = 1e-9

Path = RayBundle | ArcBundle


# ------------------------------------------------------------------------------------------
# the tree
# ------------------------------------------------------------------------------------------
class Solid(abc.ABC):
    """A solid: a boolean tree of leaf solids. Build with :func:`leaf`, :func:`union`,
    :func:`intersection`, :func:`difference` and :func:`complement`."""

    # -- structure ---------------------------------------------------------------------------
    @property
    @abc.abstractmethod
    def leaves(self) -> tuple[Leaf, ...]:
        """The leaves in depth-first order (their labels are unique in the tree)."""

    @property
    def labels(self) -> tuple[str, ...]:
        """Labels of :attr:`leaves`, in the same order."""
        return tuple(lf.label for lf in self.leaves)

    def leaf(self, label: str) -> Leaf:
        """The leaf called ``label`` (:class:`UnknownNameError` listing the labels otherwise)."""
        for lf in self.leaves:
            if lf.label == label:
                return lf
        raise UnknownNameError("leaf label", label, self.labels)

    @abc.abstractmethod
    def _compose(self, values: Iterator[Any], op: _Ops) -> Any: ...

    @abc.abstractmethod
    def _bounding(self, outer: bool) -> Solid | None:
        """This tree with every perturbed leaf replaced by its outer (``outer``) or inner offset
        primitive, flipping at negations, so that ``inner ⊂ self ⊂ outer``; ``None`` when an
        offset is unbounded or empty."""

    @functools.cached_property
    def _bounds(self) -> tuple[Solid | None, Solid | None]:
        if all(isinstance(lf.surface, Primitive) for lf in self.leaves):
            return None, None
        return self._bounding(True), self._bounding(False)

    # -- point queries -------------------------------------------------------------------------
    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """Min/max-composed signed distance [m], shape (N,); negative inside.

        Exact away from edges and corners; there it bounds the true distance.
        """
        p = as_points(points)
        return self._compose(iter([lf.surface._signed_distance(p) for lf in self.leaves]), _SD)

    def contains(self, points: ArrayLike) -> np.ndarray:
        """Exact boolean membership (strictly inside every relevant leaf), shape (N,)."""
        p = as_points(points)
        return self._contains(p)

    def _contains(self, p: FloatArray) -> np.ndarray:
        return self._compose(iter([lf._inside(p) for lf in self.leaves]), _BOOL)

    # -- casting ---------------------------------------------------------------------------------
    def cast_rays(
        self,
        origins: ArrayLike,
        directions: ArrayLike,
        *,
        max_distance: float | ArrayLike = np.inf,
    ) -> RayHits:
        """First crossing of the boundary along each ray ``origin + t·direction``.

        Parameters
        ----------
        origins : (N, 3) array_like
            Start points [m] (one (3,) point is broadcast against the directions).
        directions : (N, 3) array_like
            Directions (normalised; ``t`` is then in metres). One direction is broadcast.
        max_distance : float or (N,) array_like, optional
            Largest ``t`` [m] searched, ``> 0`` (``inf`` by default).

        Returns
        -------
        RayHits
            The first ``t`` in ``(0, max_distance]`` where the membership of the solid
            changes: from a start inside, the first exit; from outside, the first entry.

        Raises
        ------
        InvalidInputError
            Non-finite or mis-shaped input, mismatched lengths, ``max_distance <= 0``.
        DegenerateError
            A zero-length direction.
        """
        o = as_points(origins, "origins")
        d = as_directions(directions, "directions")
        o, d = _match_rows(("origins", o), ("directions", d))
        n = o.shape[0]
        hi = _limits(max_distance, n, "max_distance")
        path = RayBundle(o, d)
        hit, s, pts, nrm, idx = self._first_crossing(path, np.zeros(n), hi)
        return RayHits(hit, s, pts, nrm, idx, self._labels_of(idx))

    def cast_arcs(
        self,
        starts: ArrayLike,
        centers: ArrayLike,
        axes: ArrayLike,
        *,
        max_angle: float | ArrayLike = 2.0 * np.pi,
    ) -> ArcHits:
        """First crossing of the boundary along circular arcs.

        The arc is the start point rotated right-handedly about the line through ``center``
        along ``axis`` by ``θ ∈ (0, max_angle]``; its radius is the start's distance from that
        line. Crossings are exact (roots of the leaf's implicit function restricted to the
        circle, a trigonometric polynomial; bracketed and refined on perturbed walls).

        Parameters
        ----------
        starts : (N, 3) array_like
            Start points [m].
        centers : (N, 3) or (3,) array_like
            A point of each rotation axis [m].
        axes : (N, 3) or (3,) array_like
            Rotation axis directions (normalised).
        max_angle : float or (N,) array_like, optional
            Largest angle searched [rad], ``> 0``; values above ``2π`` search one full turn.

        Returns
        -------
        ArcHits

        Raises
        ------
        DegenerateError
            A start on (within 1e-9 m of) its rotation axis, or a zero-length axis.
        InvalidInputError
            Non-finite or mis-shaped input, mismatched lengths, ``max_angle <= 0``.
        """
        s0 = as_points(starts, "starts")
        c = as_points(centers, "centers")
        a = as_directions(axes, "axes")
        s0, c, a = _match_rows(("starts", s0), ("centers", c), ("axes", a))
        n = s0.shape[0]
        hi = np.minimum(_limits(max_angle, n, "max_angle"), 2.0 * np.pi)
        q = s0 - c
        h = np.einsum("ij,ij->i", q, a)
        foot = c + h[:, None] * a
        radial = s0 - foot
        radius = np.linalg.norm(radial, axis=1)
        if np.any(radius < MIN_ARC_RADIUS):
            bad = int(np.argmax(radius < MIN_ARC_RADIUS))
            raise DegenerateError(
                f"arc start row {bad} lies on its rotation axis (radius {radius[bad]:.3g} m "
                f"< {MIN_ARC_RADIUS:g} m)"
            )
        e1 = radial / radius[:, None]
        e2 = np.cross(a, e1)
        path = ArcBundle(foot, e1, e2, radius)
        hit, ang, pts, nrm, idx = self._first_crossing(path, np.zeros(n), hi)
        length = np.where(hit, ang * radius, np.inf)
        return ArcHits(hit, ang, length, radius, pts, nrm, idx, self._labels_of(idx))

    # -- the event walk --------------------------------------------------------------------------
    def _labels_of(self, idx: np.ndarray) -> np.ndarray:
        table = np.array([*self.labels, None], dtype=object)
        return table[idx]  # index -1 picks the trailing None

    def _first_crossing(
        self, path: Path, lo: FloatArray, hi: FloatArray
    ) -> tuple[np.ndarray, FloatArray, FloatArray, FloatArray, np.ndarray]:
        """The first parameter in ``(lo, hi]`` where the solid's membership changes."""
        return first_crossing(self, path, lo, self._prune(path, lo, hi))

    @functools.cached_property
    def _length_scale(self) -> float:
        """Largest coordinate or dimension of any leaf [m] (scales the merge tolerance)."""
        return max(surface_scale(lf.surface) for lf in self.leaves)

    def _prune(self, path: Path, lo: FloatArray, hi: FloatArray) -> FloatArray:
        """Cap ``hi`` by an exact bound on the first crossing when walls are perturbed.

        With ``inner ⊂ self ⊂ outer`` (the offset trees), a path starting inside ``self``
        leaves it no later than it leaves ``outer``, and one starting outside enters it no
        later than it enters ``inner``; both bounds are cheap exact casts. Rows starting
        within 1e-9 of a wall are left alone.
        """
        outer, inner = self._bounds
        if outer is None or inner is None:
            return hi
        rows = np.arange(path.n)
        start = path.point(rows, lo)
        values = [lf.surface._signed_distance(start) for lf in self.leaves]
        clear = np.all(np.abs(np.stack(values)) > 1e-9, axis=0)
        inside = self._compose(iter([v < 0.0 for v in values]), _BOOL)
        bound = np.full(path.n, np.inf)
        for tree, sel in ((outer, inside & clear), (inner, ~inside & clear)):
            if np.any(sel):
                sub = subpath(path, sel)
                hit, t, *_ = tree._first_crossing(sub, lo[sel], hi[sel])
                bound[sel] = np.where(hit, t, np.inf)
        slack = 1e-9 / path.speed
        return np.where(np.isfinite(bound), np.minimum(hi, bound + slack), hi)


class _Ops:
    """The binary operations of a tree evaluation: booleans or min/max distances."""

    def __init__(
        self,
        union: Callable[[Any, Any], Any],
        intersection: Callable[[Any, Any], Any],
        negate: Callable[[Any], Any],
    ) -> None:
        self.union = union
        self.intersection = intersection
        self.negate = negate


_BOOL = _Ops(np.logical_or, np.logical_and, np.logical_not)
_SD = _Ops(np.minimum, np.maximum, np.negative)


def _check_labels(leaves: Sequence[Leaf]) -> None:
    seen: set[str] = set()
    for lf in leaves:
        if lf.label in seen:
            raise InvalidInputError(
                f"duplicate leaf label {lf.label!r} in CSG tree; labels must be unique"
            )
        seen.add(lf.label)


def _as_solid(value: object, where: str) -> Solid:
    if not isinstance(value, Solid):
        raise InvalidInputError(f"{where} must be a Solid, got {type(value).__name__}")
    return value


@dataclass(frozen=True, eq=False)
class Leaf(Solid):
    """The solid ``{x : surface.signed_distance(x) < 0}`` of one wall, named ``label``.

    Parameters
    ----------
    surface : Primitive or PerturbedSurface
        The wall (its solid is where its implicit function is negative).
    label : str
        Non-empty name, unique in a tree; casting reports it for every hit on this wall.
    margin : float, optional
        Membership is ``f < margin`` [m] (default 0). A construction half-space that joins
        pieces of a union on a shared face gets a tiny positive margin (a negative one under a
        complement), so that points on the face itself — a path lying in it, a start on it —
        are in the free space even when the two pieces' planes differ by rounding. Crossings
        (and so casting) are those of ``f = 0``.
    """

    surface: Any  # Primitive | PerturbedSurface
    label: str
    margin: float = 0.0  # [m]

    def __post_init__(self) -> None:
        from tactile_opt.geometry.perturbation import PerturbedSurface

        if not isinstance(self.surface, Primitive | PerturbedSurface):
            raise InvalidInputError(
                f"Leaf surface must be a Primitive or PerturbedSurface, got "
                f"{type(self.surface).__name__}"
            )
        if not isinstance(self.label, str) or not self.label:
            raise InvalidInputError(f"Leaf label must be a non-empty str, got {self.label!r}")
        margin = self.margin
        if isinstance(margin, bool) or not isinstance(margin, int | float | np.floating):
            raise InvalidInputError(f"Leaf margin must be a number, got {margin!r}")
        if not np.isfinite(margin):
            raise InvalidInputError(f"Leaf margin must be finite, got {margin}")
        object.__setattr__(self, "margin", float(margin))

    @property
    def leaves(self) -> tuple[Leaf, ...]:
        return (self,)

    def _compose(self, values: Iterator[Any], op: _Ops) -> Any:
        return next(values)

    def _bounding(self, outer: bool) -> Solid | None:
        if isinstance(self.surface, Primitive):
            return self
        prim = self.surface._offsets[0 if outer else 1]
        return None if prim is None else Leaf(prim, self.label, self.margin)

    def _inside(self, points: FloatArray) -> np.ndarray:
        return self.surface._signed_distance(points) < self.margin

    def _path_roots(self, path: Path, lo: FloatArray, hi: FloatArray) -> FloatArray:
        """Crossings with parameter in ``(lo, hi]``, sorted, ``inf``-padded, shape (N, M)."""
        if isinstance(self.surface, Primitive):
            r = path.primitive_roots(self.surface)
            ok = (r > lo[:, None]) & (r <= hi[:, None])  # NaN compares False
            r = np.sort(np.where(ok, r, np.inf), axis=1)
            keep = np.isfinite(r).any(axis=0)
            return r[:, keep] if not keep.all() else r
        return self.surface._path_roots(path, lo, hi)


@dataclass(frozen=True, eq=False)
class _Nary(Solid):
    children: tuple[Solid, ...]
    _leaves: tuple[Leaf, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        name = type(self).__name__.lower()
        kids = tuple(self.children)
        if not kids:
            raise DegenerateError(f"{name}() needs at least one solid, got none")
        for i, kid in enumerate(kids):
            _as_solid(kid, f"{name} argument {i}")
        object.__setattr__(self, "children", kids)
        leaves = tuple(lf for kid in kids for lf in kid.leaves)
        _check_labels(leaves)
        object.__setattr__(self, "_leaves", leaves)

    @property
    def leaves(self) -> tuple[Leaf, ...]:
        return self._leaves

    def _bounding(self, outer: bool) -> Solid | None:
        kids = [kid._bounding(outer) for kid in self.children]
        if any(kid is None for kid in kids):
            return None
        return type(self)(tuple(kids))  # type: ignore[arg-type]


@dataclass(frozen=True, eq=False)
class Union(_Nary):
    """Points inside any child (signed distance: the minimum)."""

    def _compose(self, values: Iterator[Any], op: _Ops) -> Any:
        out = self.children[0]._compose(values, op)
        for kid in self.children[1:]:
            out = op.union(out, kid._compose(values, op))
        return out


@dataclass(frozen=True, eq=False)
class Intersection(_Nary):
    """Points inside every child (signed distance: the maximum)."""

    def _compose(self, values: Iterator[Any], op: _Ops) -> Any:
        out = self.children[0]._compose(values, op)
        for kid in self.children[1:]:
            out = op.intersection(out, kid._compose(values, op))
        return out


@dataclass(frozen=True, eq=False)
class Difference(Solid):
    """Points inside ``a`` and not inside ``b`` (signed distance ``max(f_a, -f_b)``)."""

    a: Solid
    b: Solid
    _leaves: tuple[Leaf, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        _as_solid(self.a, "difference argument a")
        _as_solid(self.b, "difference argument b")
        leaves = self.a.leaves + self.b.leaves
        _check_labels(leaves)
        object.__setattr__(self, "_leaves", leaves)

    @property
    def leaves(self) -> tuple[Leaf, ...]:
        return self._leaves

    def _bounding(self, outer: bool) -> Solid | None:
        a, b = self.a._bounding(outer), self.b._bounding(not outer)
        return None if a is None or b is None else Difference(a, b)

    def _compose(self, values: Iterator[Any], op: _Ops) -> Any:
        first = self.a._compose(values, op)
        return op.intersection(first, op.negate(self.b._compose(values, op)))


@dataclass(frozen=True, eq=False)
class Complement(Solid):
    """Points not inside ``solid`` (signed distance ``-f``)."""

    solid: Solid

    def __post_init__(self) -> None:
        _as_solid(self.solid, "complement argument")

    @property
    def leaves(self) -> tuple[Leaf, ...]:
        return self.solid.leaves

    def _bounding(self, outer: bool) -> Solid | None:
        inner = self.solid._bounding(not outer)
        return None if inner is None else Complement(inner)

    def _compose(self, values: Iterator[Any], op: _Ops) -> Any:
        return op.negate(self.solid._compose(values, op))


# ------------------------------------------------------------------------------------------
# builders and argument helpers
# ------------------------------------------------------------------------------------------
def leaf(surface: Any, label: str, *, margin: float = 0.0) -> Leaf:
    """The solid of one wall (see :class:`Leaf`)."""
    return Leaf(surface, label, margin)


def union(*solids: Solid) -> Solid:
    """Union of one or more solids (a single solid is returned as is)."""
    if len(solids) == 1:
        return _as_solid(solids[0], "union argument 0")
    return Union(solids)


def intersection(*solids: Solid) -> Solid:
    """Intersection of one or more solids (a single solid is returned as is)."""
    if len(solids) == 1:
        return _as_solid(solids[0], "intersection argument 0")
    return Intersection(solids)


def difference(a: Solid, b: Solid) -> Solid:
    """Points of ``a`` not in ``b``."""
    return Difference(a, b)


def complement(a: Solid) -> Solid:
    """Points not in ``a`` (e.g. the free space outside a solid obstacle)."""
    return Complement(a)


def _match_rows(*named: tuple[str, FloatArray]) -> tuple[FloatArray, ...]:
    """Broadcast single rows against the common length; mismatched lengths raise."""
    lengths = {arr.shape[0] for _, arr in named if arr.shape[0] != 1}
    if len(lengths) > 1:
        desc = ", ".join(f"{name} {arr.shape[0]}" for name, arr in named)
        raise InvalidInputError(f"row counts must match (or be 1), got {desc}")
    n = lengths.pop() if lengths else 1
    return tuple(
        np.ascontiguousarray(np.broadcast_to(arr, (n, 3))) if arr.shape[0] != n else arr
        for _, arr in named
    )


def _limits(value: float | ArrayLike, n: int, name: str) -> FloatArray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be numeric, got {value!r}") from exc
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise InvalidInputError(f"{name} must be a scalar or have shape ({n},), got {arr.shape}")
    if np.any(np.isnan(arr)) or np.any(arr <= 0.0):
        bad = int(np.argmax(np.isnan(arr) | (arr <= 0.0)))
        raise InvalidInputError(f"{name} must be > 0 (inf allowed); row {bad} is {arr[bad]}")
    return arr
