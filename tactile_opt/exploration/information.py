r"""The pieces of the information objective (numpy only): predicted contacts, the distance
Jacobian, the information a touch adds, and the empty-cone angle.

A touch at ``x`` on a surface with parameters θ measures its geometric distance
``d(x; θ) = 0`` with noise σ. With the map's covariance Σ of θ and ``g = ∂d/∂θ`` at ``x``, the
posterior covariance after the touch is the rank-one update

.. math::  Σ' = Σ - \frac{Σ gᵀ g Σ}{σ² + g Σ gᵀ},

so (matrix determinant lemma) the D-optimal gain — the decrease of ``½ log det Σ`` — is

.. math::  I_D(x) = ½ \log\left(1 + \frac{g Σ gᵀ}{σ²}\right)   [nat],

the A-optimal gain, the relative decrease of the trace, is

.. math::  I_A(x) = \frac{g Σ Σ gᵀ}{(σ² + g Σ gᵀ)\, \operatorname{tr} Σ},

and the c-optimal gain (``"C"``) is the information on the one parameter that limits the
identification: of the dimensions the primitive's kind is judged on
(:attr:`~tactile_opt.kinds.base.PrimitiveKind.dimension_index`), the one of largest relative
variance ``Σ_kk / θ_k²`` (the rule judges every dimension by its relative error, so this is the
dimension farthest from the tolerance), and

.. math::  I_C(x) = -½ \log\left(1 - \frac{(Σ gᵀ)_k²}{(σ² + g Σ gᵀ)\, Σ_{kk}}\right)   [nat],

the decrease of ``½ log`` of that dimension's marginal variance, the pose and every nuisance
parameter integrated out. A reducer's taper is judged on its half-angle alone; D spends touches
on its apex and axis as well, C places them where they pin the angle (at the two ends of the
taper). A kind judged on no dimension (a plane) falls back to D
(:func:`primitive_information_gain`). C is not the default: on fresh draws 7200–7209
(``benchmarks/bench_info_criteria.py``) it identified as many reducers, eccentric reducers
and elbows as D (5, 5, 10 and 10 of 10 against 5, 5, 9, 10), with fewer touches on the elbows
and the generic shape and more on the junction (53.7 against 43.3) and the eccentric reducer.

Both hold for a rank-deficient Σ (an over-parameterised ``to_params()`` vector: the update
acts on its range, which is the minimal parameters' covariance seen through their Jacobian).
The map's covariances are in natural parameters (a constrained joint fit keeps no other), so
``g`` is :func:`~tactile_opt.fitting.prediction.natural_distance_gradients`, re-exported here
as :func:`distance_gradients`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_positive
from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.fitting.prediction import natural_distance_gradients as distance_gradients
from tactile_opt.geometry import Primitive
from tactile_opt.kinds.registry import kind_of

__all__ = [
    "CRITERIA",
    "distance_gradients",
    "empty_cone_angles",
    "first_exits",
    "information_gain",
    "limiting_dimension",
    "primitive_information_gain",
]

#: Optimality criteria of :func:`information_gain`.
CRITERIA = ("D", "A", "C")


def information_gain(
    covariance: ArrayLike,
    gradients: ArrayLike,
    sigma: float,
    criterion: str = "D",
    dimension: int | None = None,
) -> FloatArray:
    """Information one touch adds at each of ``M`` places (see the module docstring).

    Parameters
    ----------
    covariance : (n, n) array_like
        Current covariance Σ of the parameters [parameter units²].
    gradients : (M, n) array_like
        Distance Jacobian rows ``g`` at the candidate contacts.
    sigma : float
        Touch noise standard deviation [m].
    criterion : {"D", "A", "C"}
        ``"D"``: ``½ log(1 + gΣgᵀ/σ²)`` [nat]; ``"A"``: relative trace decrease [1];
        ``"C"``: decrease of ``½ log Σ_kk`` of parameter ``k = dimension`` [nat].
    dimension : int, optional
        Index ``k`` of the parameter ``"C"`` is about (required with it, ignored otherwise).

    Returns
    -------
    (M,) ndarray
        Gains, ``>= 0`` (0 where Σ is not finite).
    """
    if criterion not in CRITERIA:
        raise UnknownNameError("information criterion", criterion, CRITERIA)
    if criterion == "C" and dimension is None:
        raise InvalidInputError('criterion "C" needs the index of its dimension')
    sigma = as_positive(sigma, "sigma")
    cov = np.asarray(covariance, dtype=float)
    g = np.atleast_2d(np.asarray(gradients, dtype=float))
    if not np.all(np.isfinite(cov)):
        return np.zeros(g.shape[0])
    sg = g @ cov  # (M, n)
    q = np.maximum(np.einsum("ij,ij->i", sg, g), 0.0)
    if criterion == "D":
        return 0.5 * np.log1p(q / (sigma * sigma))
    if criterion == "C":
        k = int(dimension)  # type: ignore[arg-type]
        if not 0 <= k < cov.shape[0]:
            raise InvalidInputError(f"dimension {k} outside the {cov.shape[0]} parameters")
        v = float(cov[k, k])
        if v <= 0.0:
            return np.zeros(g.shape[0])
        drop = sg[:, k] ** 2 / ((sigma * sigma + q) * v)
        return -0.5 * np.log1p(-np.clip(drop, 0.0, 1.0 - 1e-12))
    tr = float(np.trace(cov))
    if tr <= 0.0:
        return np.zeros(g.shape[0])
    return np.einsum("ij,ij->i", sg, sg) / ((sigma * sigma + q) * tr)


def limiting_dimension(primitive: Primitive, covariance: ArrayLike) -> int | None:
    """Index, in ``primitive.to_params()``, of the judged dimension of largest relative
    variance ``Σ_kk / θ_k²`` (module docstring); ``None`` for a kind judged on none, or when
    no judged variance is finite."""
    theta = primitive.to_params()
    cov = np.asarray(covariance, dtype=float)
    best, worst = None, -1.0
    for k in kind_of(primitive).dimension_index.values():
        rel = cov[k, k] / max(theta[k] * theta[k], 1e-300)
        if np.isfinite(rel) and rel > worst:
            best, worst = k, float(rel)
    return best


def primitive_information_gain(
    primitive: Primitive,
    covariance: ArrayLike,
    gradients: ArrayLike,
    sigma: float,
    criterion: str = "D",
) -> FloatArray:
    """:func:`information_gain` of touches on ``primitive``; ``"C"`` is about its
    :func:`limiting_dimension`, and falls back to ``"D"`` for a kind judged on no dimension."""
    if criterion == "C":
        k = limiting_dimension(primitive, covariance)
        if k is None:
            return information_gain(covariance, gradients, sigma, "D")
        return information_gain(covariance, gradients, sigma, "C", k)
    return information_gain(covariance, gradients, sigma, criterion)


def empty_cone_angles(origin: ArrayLike, directions: ArrayLike, points: ArrayLike) -> FloatArray:
    """Angle from each direction to the nearest touched point seen from ``origin`` [rad].

    The Best Cone's objective evaluated at given axes: ``min_i angle(d, u_i)`` with ``u_i`` the
    unit directions from ``origin`` to ``points`` (points within 1 µm of it carry no direction
    and are ignored); ``π`` with no points.

    Parameters
    ----------
    origin : (3,) array_like
        The tip [m].
    directions : (M, 3) array_like
        Unit directions.
    points : (N, 3) array_like
        Touched points [m].

    Returns
    -------
    (M,) ndarray in ``[0, π]``
    """
    o = np.asarray(origin, dtype=float).reshape(3)
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    rel = p - o
    dist = np.linalg.norm(rel, axis=1)
    keep = dist > 1e-6
    if not np.any(keep):
        return np.full(d.shape[0], np.pi)
    u = rel[keep] / dist[keep, None]
    return np.arccos(np.clip((d @ u.T).max(axis=1), -1.0, 1.0))


def first_exits(
    primitives: list[Primitive],
    free_sides: list[float],
    origin: ArrayLike,
    directions: ArrayLike,
    max_distance: ArrayLike,
    *,
    min_distance: float = 2e-3,
    holes: Sequence[Any] | None = None,
    hole_radius: float = 0.0,
    unions: Sequence[Sequence[int]] | None = None,
    union_margin: float = 0.005,
    sections: Sequence[Sequence[tuple[FloatArray, FloatArray]]] | None = None,
    touched: Sequence[Any] | None = None,
    touched_radius: float = 0.0,
) -> tuple[FloatArray, np.ndarray]:
    """Where rays from ``origin`` first leave the free side of any of ``primitives``.

    The map's model of a contact: a wall is touched where the tip crosses a surface from its
    free side to its rock side. ``free_sides[k]`` is the sign of ``primitives[k]``'s signed
    distance on its free side (-1: inside, e.g. a bore; +1: outside). Primitives are infinite
    surfaces, but a wall is not: where the tip has been on a surface's rock side, that surface
    has a hole (the main bore's surface where the lateral bore leaves it). ``holes[k]``, a
    k-d tree (:class:`scipy.spatial.cKDTree`) of points on ``primitives[k]`` or None, removes
    the crossings within ``hole_radius`` of them. Where two bores join, the free space is
    their union: ``unions[k]`` lists the primitives ``j`` whose free side (deeper than
    ``union_margin``) has no wall of ``primitives[k]`` (the main bore's surface inside the
    lateral bore, and the lateral's inside the main). Where a fitting's pieces meet at a
    seam, each is a wall on its own side only: ``sections[k]`` lists half-spaces
    ``(point, normal)`` outside of which (deeper than ``union_margin``) ``primitives[k]`` is
    no wall (an elbow's bend beyond its seam with a leg, the leg's infinite cylinder beyond it
    into the bend). A touch overrules a union: within ``touched_radius`` of one of
    ``primitives[k]``'s own touches (``touched[k]``, a k-d tree or None) its crossing is never
    void (a tee's branch cylinder, infinite, reaches through the run's far wall, which the
    union alone would remove even where the tip has touched it).

    Parameters
    ----------
    primitives : list of Primitive
        The map's surfaces.
    free_sides : list of float
        ``±1`` per primitive.
    origin : (3,) array_like
        Ray origin (the tip) [m].
    directions : (M, 3) array_like
        Unit directions.
    max_distance : (M,) array_like
        Rays end here (the workspace) [m].
    min_distance : float
        Crossings nearer than this are ignored (the wall the tip rests against) [m].
    holes : sequence of cKDTree or None, optional
        Per primitive, points of its surface where it is known to be absent (see above).
    hole_radius : float
        Radius of a hole around each such point [m].
    unions : sequence of sequence of int, optional
        Per primitive, the indices of the primitives it is joined to by a union (see above).
    union_margin : float
        Depth [m] into a joined primitive's free side (or beyond a seam) past which a crossing
        is void.
    sections : sequence of sequence of ((3,) ndarray, (3,) ndarray), optional
        Per primitive, the half-spaces ``(x − point)·normal >= −union_margin`` it is a wall in.
    touched : sequence of cKDTree or None, optional
        Per primitive, its supporting touches.
    touched_radius : float
        Radius [m] about each touch within which a union does not void its primitive.

    Returns
    -------
    t : (M,) ndarray
        Distance to the predicted contact [m] (``inf``: none within ``max_distance``).
    which : (M,) int ndarray
        Index into ``primitives`` of the surface touched (-1: none).
    """
    o = np.asarray(origin, dtype=float).reshape(1, 3)
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    limit = np.broadcast_to(np.asarray(max_distance, dtype=float), (d.shape[0],))
    best_t = np.full(d.shape[0], np.inf)
    which = np.full(d.shape[0], -1, dtype=np.int64)
    eps = 1e-4
    for k, (prim, side) in enumerate(zip(primitives, free_sides, strict=True)):
        roots = prim.intersect_ray(np.broadcast_to(o, d.shape), d)
        for c in range(roots.shape[1]):
            t = roots[:, c]
            ok = np.isfinite(t) & (t > min_distance) & (t <= limit) & (t < best_t)
            if not np.any(ok):
                continue
            before = prim.signed_distance(o + (np.where(ok, t, 0.0) - eps)[:, None] * d)
            after = prim.signed_distance(o + (np.where(ok, t, 0.0) + eps)[:, None] * d)
            ok &= (np.sign(before) == side) & (np.sign(after) == -side)
            x = o + np.where(ok, t, 0.0)[:, None] * d
            near = None
            if touched is not None and touched[k] is not None and touched_radius > 0:
                # a crossing next to the primitive's own touch is a wall whatever the union says
                gap, _ = touched[k].query(x, distance_upper_bound=touched_radius)
                near = np.isfinite(gap)
            ok = _trim(ok, x, k, primitives, free_sides, holes, hole_radius, unions, union_margin,
                       sections, near)
            best_t = np.where(ok, t, best_t)
            which = np.where(ok, k, which)
    return best_t, which


def _trim(
    ok: np.ndarray,
    x: FloatArray,
    k: int,
    primitives: list[Primitive],
    free_sides: list[float],
    holes: Sequence[Any] | None,
    hole_radius: float,
    unions: Sequence[Sequence[int]] | None,
    union_margin: float,
    sections: Sequence[Sequence[tuple[FloatArray, FloatArray]]] | None = None,
    near: np.ndarray | None = None,
) -> np.ndarray:
    """``ok`` without the crossings ``x`` (M, 3) of ``primitives[k]`` in its holes, outside its
    section, or deeper than ``union_margin`` in the free side of a primitive it is joined to
    within that one's section, unless ``near`` (M,) marks them next to its own touches (see
    :func:`first_exits`)."""

    def inside(j: int) -> np.ndarray:
        out = np.ones(x.shape[0], dtype=bool)
        for point, normal in () if sections is None else sections[j]:
            out &= (x - point) @ normal >= -union_margin
        return out

    ok = ok & inside(k)
    tree = None if holes is None else holes[k]
    if tree is not None and hole_radius > 0 and np.any(ok):
        gap, _ = tree.query(x[ok], distance_upper_bound=hole_radius)
        sub = ok.copy()
        sub[ok] = ~np.isfinite(gap)
        ok = sub
    for j in () if unions is None else unions[k]:
        if not np.any(ok):
            break
        void = (free_sides[j] * primitives[j].signed_distance(x) > union_margin) & inside(j)
        ok = ok & ~(void if near is None else void & ~near)
    return ok
