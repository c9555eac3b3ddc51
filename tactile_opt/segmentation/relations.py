"""Relations between mapped primitives and the constrained joint fits that enforce them.

A relation is applied when the unconstrained fits already agree with it within their
uncertainty (3 standard deviations, plus 3σ of touch noise for positions) *and* the joint fit
is consistent with the noise (χ² test of :mod:`~tactile_opt.segmentation.seeds`):

============================== ==================== =========================================
name                           kinds                detected when
============================== ==================== =========================================
``sphere-tangent-cylinder``    sphere, cylinder     equal radii; sphere centre on the axis
``intersecting-cylinders``     cylinder, cylinder   axes not parallel; axis lines meet
``plane-perpendicular-cylinder`` plane, cylinder    plane normal parallel to the axis
``cylinder-coaxial-cone``      cylinder, cone       one axis; a half-angle above 0 (a reducer)
``cylinder-tangent-torus``     cylinder, torus      tube radius = radius; axis tangent to the
                                                    centre circle (an elbow's end)
``elbow``                      cylinder, torus,     both cylinders tangent to the torus (a
                               cylinder             whole elbow: :func:`detect_elbow`)
``reducer``                    cylinder, cone,      both cylinders coaxial with the cone (a
                               cylinder             whole reducer: :func:`detect_reducer`)
``eccentric-reducer``          cylinder, cone,      parallel cylinders touching along a line
                               cylinder             (a whole eccentric reducer:
                                                    :func:`detect_eccentric_reducer`)
============================== ==================== =========================================

``elbow`` and the reducers join three primitives and are tried before the pairwise relations:
a bend's radius is poorly determined by its own touches (a 45° bend needs several times the
touches of a 90° one), and both legs' tangency leaves it the only free parameter of the bend.
Both re-partition the touches between their pieces by the fitted seams
(:func:`fit_pieces`): near a seam the nearest-surface assignment mixes the pieces, and the
touches a pipe takes from a shallow taper's ends are the ones that pin its half-angle
(reducer draw 7205 of the fittings library, 73 taper touches: the map's cone held 55 of them
and was 15.7 % off in half-angle; re-partitioned by both seams it holds all 73 and is 2.2 %
off, as the fit of the 73 true taper touches, 2.8 %). The tangency
tests are in :mod:`~tactile_opt.segmentation.joints`. A primitive that takes
part in a relation carries a :class:`RelationLink` (the relation, its partner's id and the
joint fit's residuals), never a string to parse.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import InvalidInputError, TactileOptError
from tactile_opt.fitting import (
    ConstrainedFitResult,
    FitResult,
    fit,
    fit_cylinder_coaxial_cone,
    fit_cylinder_tangent_torus,
    fit_eccentric_reducer,
    fit_elbow,
    fit_intersecting_cylinders,
    fit_plane_perpendicular,
    fit_reducer,
    fit_sphere_tangent_cylinder,
)
from tactile_opt.fitting.constrained import CONSTRAINTS
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.geometry import Cone, Cylinder, Plane, Sphere, Torus
from tactile_opt.geometry.frames import axis_angle
from tactile_opt.segmentation.joints import (
    bend_from_legs,
    coaxial_cone,
    coaxial_pipes,
    eccentric_pipes,
    eccentric_taper,
    eccentric_taper_through,
    elbow_pieces,
    reducer_pieces,
    tangent_torus,
)
from tactile_opt.segmentation.seeds import consistent

__all__ = [
    "ECCENTRIC_REDUCER",
    "ELBOW",
    "REDUCER",
    "RELATIONS",
    "WHOLE_FITTINGS",
    "Relation",
    "RelationLink",
    "WholeFit",
    "axis_gap",
    "detect_eccentric_reducer",
    "detect_elbow",
    "detect_reducer",
    "detect_relation",
    "fit_elbow_pieces",
    "fit_pieces",
    "related_by",
]

#: Number of standard deviations within which a relation is "supported by the data".
N_STD = 3.0
#: Name of the three-primitive relation of a whole elbow (its joint fit's constraint name).
ELBOW = "elbow"
#: Name of the three-primitive relation of a whole concentric reducer.
REDUCER = "reducer"
#: Name of the three-primitive relation of a whole eccentric reducer.
ECCENTRIC_REDUCER = "eccentric-reducer"
#: The kinds an eccentric reducer's taper may have been grown as
#: (:func:`detect_eccentric_reducer`).
ECCENTRIC_MIDDLES = ("cone", "cylinder", "sphere", "torus")
#: Most re-partitions of an elbow's or a reducer's touches by its fitted seams
#: (:func:`fit_pieces`).
ELBOW_ROUNDS = 3


@dataclass(frozen=True)
class Relation:
    """A constraint between two primitive kinds (in the order of the joint fit)."""

    name: str
    kinds: tuple[str, str]
    n_constraints: int
    detect: Callable[[FitResult, FitResult, float], bool]
    fit: Callable[..., ConstrainedFitResult]


@dataclass(frozen=True)
class RelationLink:
    """A relation applied to a mapped primitive: which one, with whom, and how well.

    Attributes
    ----------
    relation : str
        Name of the :class:`Relation` (e.g. ``"sphere-tangent-cylinder"``).
    partner : int
        Id of the other primitive of the joint fit.
    rms : float
        RMS of this primitive's residuals under the joint fit [m].
    constraint_residual : float
        ``max |g|`` of the joint fit's constraints (local units).

    JSON form (:meth:`to_dict`): ``{"relation": str, "partner": int, "rms": float,
    "constraint_residual": float}`` (runs recorded before these links stored
    ``"relation:partner"`` strings).
    """

    relation: str
    partner: int
    rms: float = 0.0
    constraint_residual: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.relation, str) or not self.relation:
            raise InvalidInputError(
                f"RelationLink.relation must be a non-empty string, got {self.relation!r}"
            )
        if isinstance(self.partner, bool) or not isinstance(self.partner, (int, np.integer)):
            raise InvalidInputError(f"RelationLink.partner must be an int, got {self.partner!r}")
        object.__setattr__(self, "partner", int(self.partner))
        object.__setattr__(self, "rms", float(self.rms))
        object.__setattr__(self, "constraint_residual", float(self.constraint_residual))

    @classmethod
    def of(
        cls, relation: str, joint: ConstrainedFitResult, j: int, partner: int
    ) -> RelationLink:
        """The link of the ``j``-th primitive of ``joint`` to ``partner``."""
        res = np.asarray(joint.residuals[j], dtype=float)
        rms = float(np.sqrt(np.mean(res * res))) if res.size else 0.0
        return cls(relation, partner, rms, joint.constraint_residual)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (class docstring)."""
        return {
            "relation": self.relation,
            "partner": self.partner,
            "rms": self.rms,
            "constraint_residual": self.constraint_residual,
        }


def related_by(first: Any, second: Any) -> set[str]:
    """Names of the relations linking two mapped primitives (anything with ``id`` and
    ``relations``: a :class:`~tactile_opt.segmentation.MappedPrimitive`), from either side."""
    return {r.relation for r in first.relations if r.partner == second.id} | {
        r.relation for r in second.relations if r.partner == first.id
    }


def _trace(cov: FloatArray, sl: slice) -> float:
    v = float(np.trace(cov[sl, sl]))
    return v if np.isfinite(v) else np.inf


def _line_variance(cov: FloatArray, normal: FloatArray, lever: float) -> float:
    """Variance along ``normal`` of the point ``point + lever·axis`` of a cylinder's axis line
    (first order, from the ``[point, axis, ...]`` block of its fit's covariance)."""
    g = np.concatenate([normal, lever * normal])
    return max(float(g @ cov[:6, :6] @ g), 0.0)


def _tangent(s: FitResult, c: FitResult, sigma: float) -> bool:
    sph: Sphere = s.primitive  # type: ignore[assignment]
    cyl: Cylinder = c.primitive  # type: ignore[assignment]
    dr = abs(sph.radius - cyl.radius)
    if dr > N_STD * np.hypot(s.std["radius"], c.std["radius"]) + N_STD * sigma:
        return False
    q = sph.center - cyl.point
    off = float(np.linalg.norm(q - (q @ cyl.axis) * cyl.axis))
    spread = np.sqrt(_trace(s.covariance, slice(0, 3)) + _trace(c.covariance, slice(0, 3)))
    return bool(off <= N_STD * (spread + sigma))


def axis_gap(a: FitResult, b: FitResult) -> tuple[float, float]:
    """The distance [m] between two fitted cylinders' axis lines (along their common normal)
    and its standard deviation [m] to first order (inf for parallel axes).

    Each axis line, where it passes closest to the other, is its fitted point plus the lever
    (the distance from that point) times its axis, so a tilt of the axis counts times the lever
    (an elbow's legs 0.25 m from where they meet: a 0.0135 rad axis std moves the line 3.4 mm,
    more than the fitted points' own spread), and only the part across the common normal
    counts."""
    ca: Cylinder = a.primitive  # type: ignore[assignment]
    cb: Cylinder = b.primitive  # type: ignore[assignment]
    cross = np.cross(ca.axis, cb.axis)
    sin = float(np.linalg.norm(cross))
    w = cb.point - ca.point
    if sin < 1e-9:
        return float(np.linalg.norm(w - (w @ ca.axis) * ca.axis)), np.inf
    normal = cross / sin
    c = float(ca.axis @ cb.axis)
    lever_a = float(w @ ca.axis - c * (w @ cb.axis)) / sin**2
    lever_b = float(c * (w @ ca.axis) - w @ cb.axis) / sin**2
    var = _line_variance(a.covariance, normal, lever_a) + _line_variance(
        b.covariance, normal, lever_b
    )
    return abs(float(w @ normal)), float(np.sqrt(var)) if np.isfinite(var) else np.inf


def _intersecting(a: FitResult, b: FitResult, sigma: float) -> bool:
    ca: Cylinder = a.primitive  # type: ignore[assignment]
    cb: Cylinder = b.primitive  # type: ignore[assignment]
    ang_std = np.sqrt(_trace(a.covariance, slice(3, 6)) + _trace(b.covariance, slice(3, 6)))
    sin = float(np.linalg.norm(np.cross(ca.axis, cb.axis)))
    if axis_angle(ca.axis, cb.axis) <= N_STD * ang_std or sin < 1e-9:
        return False  # parallel within the uncertainty: "intersecting" is meaningless
    gap, spread = axis_gap(a, b)
    return bool(gap <= N_STD * (spread + sigma))


def _perpendicular(p: FitResult, c: FitResult, sigma: float) -> bool:
    pl: Plane = p.primitive  # type: ignore[assignment]
    cyl: Cylinder = c.primitive  # type: ignore[assignment]
    ang_std = np.sqrt(_trace(p.covariance, slice(3, 6)) + _trace(c.covariance, slice(3, 6)))
    return bool(axis_angle(pl.normal, cyl.axis) <= N_STD * ang_std + 1e-9)


#: The relations tried, in priority order (a primitive takes part in at most one).
RELATIONS: tuple[Relation, ...] = (
    Relation("sphere-tangent-cylinder", ("sphere", "cylinder"), 3, _tangent,
             fit_sphere_tangent_cylinder),
    # before intersecting-cylinders: an elbow's two legs also have meeting axes, but each
    # leg's tangency to the bend says more (4 constraints against 1)
    Relation("cylinder-tangent-torus", ("cylinder", "torus"), 4, tangent_torus,
             fit_cylinder_tangent_torus),
    Relation("cylinder-coaxial-cone", ("cylinder", "cone"), 4, coaxial_cone,
             fit_cylinder_coaxial_cone),
    Relation("intersecting-cylinders", ("cylinder", "cylinder"), 1, _intersecting,
             fit_intersecting_cylinders),
    Relation("plane-perpendicular-cylinder", ("plane", "cylinder"), 2, _perpendicular,
             fit_plane_perpendicular),
)


def detect_relation(
    relation: Relation,
    first: FitResult,
    second: FitResult,
    first_points: FloatArray,
    second_points: FloatArray,
    sigma: float,
) -> ConstrainedFitResult | None:
    """The joint fit of ``relation`` on two point groups if the unconstrained fits support it
    and the joint fit is consistent with the noise ``sigma`` [m]; None otherwise (never
    raises on a failed fit)."""
    if (first.kind, second.kind) != relation.kinds:
        return None
    if not (first.converged and second.converged):
        return None
    if not relation.detect(first, second, sigma):
        return None
    try:
        joint = relation.fit(
            first_points, second_points, sigma=sigma,
            initial=(first.primitive, second.primitive),
        )
    except TactileOptError:
        return None
    n = first_points.shape[0] + second_points.shape[0]
    dof = kind_spec(first.kind).dof + kind_spec(second.kind).dof - relation.n_constraints
    return joint if consistent(joint, sigma, n - dof) else None


@dataclass(frozen=True, eq=False)
class WholeFit:
    """A whole fitting's joint fit (an elbow or a reducer) and the touches of each piece.

    Attributes
    ----------
    joint : ConstrainedFitResult
        :func:`~tactile_opt.fitting.fit_elbow`'s result (primitives leg, bend, leg) or
        :func:`~tactile_opt.fitting.fit_reducer`'s (pipe, taper, pipe).
    members : tuple of three (N_j,) int ndarrays
        Indices into the concatenated input points (first end, middle, second end) of the
        points fitted to each piece: the seams' partition
        (:func:`~tactile_opt.segmentation.joints.elbow_pieces`,
        :func:`~tactile_opt.segmentation.joints.reducer_pieces`).
    """

    joint: ConstrainedFitResult
    members: tuple[np.ndarray, np.ndarray, np.ndarray]


def detect_elbow(
    legs: tuple[FitResult, FitResult],
    bend: FitResult,
    leg_points: tuple[FloatArray, FloatArray],
    bend_points: FloatArray,
    sigma: float,
) -> WholeFit | None:
    """The joint fit of a whole elbow (:func:`~tactile_opt.fitting.fit_elbow`: primitives
    leg, bend, leg) if both legs look tangent to the bend
    (:func:`~tactile_opt.segmentation.joints.tangent_torus`) and the joint fit is consistent
    with the noise ``sigma`` [m]; None otherwise (never raises on a failed fit).

    The touches are re-partitioned between the pieces by the fitted seams
    (:func:`~tactile_opt.segmentation.joints.elbow_pieces`) and the elbow refitted, up to
    :data:`ELBOW_ROUNDS` times or until the partition holds: near a seam the tangent surfaces
    nearly coincide, so the nearest-surface assignment of the map mixes the pieces there, and
    a bend holding leg touches is biased in its radius.

    A bend that holds leg touches may also fail the tangency test itself (45° elbow draws 7101
    and 7113 of the fittings benchmark, Best Cone, at 250 touches: free tori holding 14 and 7
    leg touches, the second 6.5° off the legs' plane, while the legs held 15 and 17 bend
    touches and met as intersecting cylinders). When the legs alone look like an elbow's
    (:func:`_meeting_legs`: one radius, axis lines that meet) the bend is started tangent to
    both (:func:`~tactile_opt.segmentation.joints.bend_from_legs`), and the joint fit with its
    touches re-partitioned decides.
    """
    if not _converged_pieces(legs, bend, "torus"):
        return None
    start: Any = bend.primitive
    if not all(tangent_torus(leg, bend, sigma) for leg in legs):
        if not _meeting_legs(legs[0], legs[1], sigma):
            return None
        ends: tuple[Cylinder, Cylinder] = (legs[0].primitive, legs[1].primitive)  # type: ignore[assignment]
        try:
            start = bend_from_legs(ends, leg_points, bend_points)
        except TactileOptError:
            return None
        if start is None:
            return None
    return _fit_stacked(ELBOW, legs, leg_points, bend_points, start, sigma)


def _meeting_legs(a: FitResult, b: FitResult, sigma: float) -> bool:
    """Two cylinder fits that look like an elbow's legs on their own: equal radii (within
    :data:`N_STD` combined standard deviations plus ``N_STD`` σ) and axis lines that meet at an
    angle (:func:`_intersecting`)."""
    ca: Cylinder = a.primitive  # type: ignore[assignment]
    cb: Cylinder = b.primitive  # type: ignore[assignment]
    dr = abs(ca.radius - cb.radius)
    if dr > N_STD * (np.hypot(a.std["radius"], b.std["radius"]) + sigma):
        return False
    return _intersecting(a, b, sigma)


def _converged_pieces(ends: tuple[FitResult, FitResult], middle: FitResult, kind: str) -> bool:
    """Two converged cylinder fits at the ends and a converged fit of ``kind`` between them."""
    return (middle.kind == kind and middle.converged
            and all(e.kind == "cylinder" and e.converged for e in ends))


def _fit_stacked(
    name: str,
    ends: tuple[FitResult, FitResult],
    end_points: tuple[FloatArray, FloatArray],
    middle_points: FloatArray,
    middle_start: Any,
    sigma: float,
) -> WholeFit | None:
    """:func:`fit_pieces` of the touches stacked as (first end, middle, second end), from the
    ends' fits and ``middle_start``."""
    pts = np.concatenate([end_points[0], middle_points, end_points[1]])
    n0, n1 = len(end_points[0]), len(middle_points)
    members = (np.arange(n0), np.arange(n0, n0 + n1), np.arange(n0 + n1, len(pts)))
    initial = (ends[0].primitive, middle_start, ends[1].primitive)
    return fit_pieces(name, pts, members, initial, sigma)


def fit_elbow_pieces(
    points: FloatArray,
    members: tuple[np.ndarray, np.ndarray, np.ndarray],
    initial: tuple[Cylinder, Torus, Cylinder],
    sigma: float,
) -> WholeFit | None:
    """:func:`fit_pieces` of a whole elbow (:func:`detect_elbow`)."""
    return fit_pieces(ELBOW, points, members, initial, sigma)


def detect_reducer(
    pipes: tuple[FitResult, FitResult],
    taper: FitResult,
    pipe_points: tuple[FloatArray, FloatArray],
    taper_points: FloatArray,
    sigma: float,
) -> WholeFit | None:
    """The joint fit of a whole concentric reducer (:func:`~tactile_opt.fitting.fit_reducer`:
    primitives pipe, taper, pipe) if both pipes look coaxial with the taper
    (:func:`~tactile_opt.segmentation.joints.coaxial_cone`), or with each other
    (:func:`~tactile_opt.segmentation.joints.coaxial_pipes`; the taper is then started on
    their axis), and the joint fit, its touches re-partitioned by the two fitted seams
    (:func:`fit_pieces`), is consistent with the noise ``sigma`` [m]; None otherwise (never
    raises on a failed fit).

    The second test is for a taper that holds touches of both pipes near its edges: their
    lever tilts the free cone off the pipes' axis (reducer draw 7101: by 0.054 rad, six times
    its bound), so it fails the first; the pipes, with most touches, still agree."""
    if not _converged_pieces(pipes, taper, "cone"):
        return None
    cone: Cone = taper.primitive  # type: ignore[assignment]
    if not all(coaxial_cone(p, taper, sigma) for p in pipes):
        if not coaxial_pipes(pipes[0], pipes[1], sigma):
            return None
        line: Cylinder = pipes[0].primitive  # type: ignore[assignment]
        axis = line.axis if float(line.axis @ cone.axis) >= 0.0 else -line.axis
        apex = line.point + float((cone.apex - line.point) @ line.axis) * line.axis
        cone = Cone(apex, axis, cone.half_angle)
    return _fit_stacked(REDUCER, pipes, pipe_points, taper_points, cone, sigma)


def detect_eccentric_reducer(
    pipes: tuple[FitResult, FitResult],
    taper: FitResult,
    pipe_points: tuple[FloatArray, FloatArray],
    taper_points: FloatArray,
    sigma: float,
) -> WholeFit | None:
    """The joint fit of a whole eccentric reducer
    (:func:`~tactile_opt.fitting.fit_eccentric_reducer`: primitives pipe, taper, pipe) if the
    two pipes are parallel and touch along a line
    (:func:`~tactile_opt.segmentation.joints.eccentric_pipes`) and the joint fit, the taper
    started on that line (:func:`~tactile_opt.segmentation.joints.eccentric_taper`) and the
    touches re-partitioned by the two fitted seams (:func:`fit_pieces`), is consistent with
    the noise ``sigma`` [m]; None otherwise (never raises on a failed fit).

    The taper may have been grown as another kind: a shallow taper's touches on one side of
    the flat line are explained by a cylinder tilted off the pipes' axis, or by a sphere or a
    torus (eccentric reducer draws 3001, 3005, 3007 of the fittings library); a free cone
    fitted to them starts the taper then. When that start fails (such a cone can be a
    near-cylinder with its apex metres away: the random example seed 1527 of the tests), the
    taper that fits its touches best through the pipes' line of contact
    (:func:`~tactile_opt.segmentation.joints.eccentric_taper_through`) starts it.

    Without it the free taper of an eccentric reducer is fitted on its own touches, and the
    pipes take those next to both seams, as in a concentric reducer: in the fittings
    benchmark on draws 7100-7119 (at 8d2fd17), 16 of the 21 runs that were not identified had
    every wall of its true kind, their worst dimension 1.3-9.4 % off."""
    if not (_converged_pieces(pipes, taper, taper.kind) and taper.kind in ECCENTRIC_MIDDLES):
        return None
    if not eccentric_pipes(pipes[0], pipes[1], sigma):
        return None
    ends: tuple[Cylinder, Cylinder] = (pipes[0].primitive, pipes[1].primitive)  # type: ignore[assignment]
    try:
        cone = taper if taper.kind == "cone" else fit(taper_points, "cone", sigma=sigma)
        start: Cone | None = eccentric_taper(ends, cone.primitive)  # type: ignore[arg-type]
    except TactileOptError:
        start = None
    if start is not None:
        whole = _fit_stacked(ECCENTRIC_REDUCER, pipes, pipe_points, taper_points, start, sigma)
        if whole is not None:
            return whole
    start = eccentric_taper_through(ends, pipe_points, taper_points)
    if start is None:
        return None
    return _fit_stacked(ECCENTRIC_REDUCER, pipes, pipe_points, taper_points, start, sigma)


#: The joint fit of each three-piece relation, and which piece each point lies on given the
#: fitted primitives (first end, middle, second end).
_PIECES: dict[str, tuple[Callable[..., ConstrainedFitResult], Callable[..., np.ndarray]]] = {
    ELBOW: (fit_elbow, lambda prims, pts: elbow_pieces((prims[0], prims[2]), prims[1], pts)),
    REDUCER: (fit_reducer, lambda prims, pts: reducer_pieces((prims[0], prims[2]), prims[1], pts)),
    ECCENTRIC_REDUCER: (
        fit_eccentric_reducer,
        lambda prims, pts: reducer_pieces((prims[0], prims[2]), prims[1], pts),
    ),
}


def fit_pieces(
    name: str,
    points: FloatArray,
    members: tuple[np.ndarray, np.ndarray, np.ndarray],
    initial: tuple[Any, Any, Any],
    sigma: float,
) -> WholeFit | None:
    """The joint fit ``name`` (a key of :data:`WHOLE_FITTINGS`) of ``points`` split into its three
    pieces by ``members`` (index arrays into ``points``), started from ``initial``; the split
    is renewed by the fitted seams (:func:`~tactile_opt.segmentation.joints.elbow_pieces`,
    :func:`~tactile_opt.segmentation.joints.reducer_pieces`) up to :data:`ELBOW_ROUNDS` times
    or until it holds. None unless the last fit converged and is consistent with the noise
    ``sigma`` [m]."""
    fitter, pieces = _PIECES[name]
    con = CONSTRAINTS[name]
    pts = np.asarray(points, dtype=float)
    joint = None
    for round_ in range(ELBOW_ROUNDS + 1):
        if any(len(m) < kind_spec(k).dof for m, k in zip(members, con.kinds, strict=True)):
            return None
        try:
            joint = fitter(*(pts[m] for m in members), sigma=sigma, initial=initial)
        except TactileOptError:
            return None
        if not joint.converged:
            return None
        if round_ == ELBOW_ROUNDS:
            break  # the last refit: keep the partition it was made on
        piece = pieces(joint.primitives, pts)
        moved = tuple(np.flatnonzero(piece == j) for j in range(3))
        if all(np.array_equal(a, b) for a, b in zip(moved, members, strict=True)):
            break
        members, initial = moved, tuple(joint.primitives)  # type: ignore[assignment]
    assert joint is not None
    n = sum(len(m) for m in members)
    dof = sum(kind_spec(k).dof for k in con.kinds) - con.n_eq
    return WholeFit(joint, members) if consistent(joint, sigma, n - dof) else None


#: The three-piece relations: name -> (the kinds the middle piece may have been grown as, its
#: detector), in the order the map tries them (both ends are cylinders).
WHOLE_FITTINGS: dict[str, tuple[tuple[str, ...], Callable[..., WholeFit | None]]] = {
    ELBOW: (("torus",), detect_elbow),
    REDUCER: (("cone",), detect_reducer),
    ECCENTRIC_REDUCER: (ECCENTRIC_MIDDLES, detect_eccentric_reducer),
}
