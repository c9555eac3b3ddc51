r"""Joint fits of several point groups under equality constraints (CasADi NLS).

Each group is a primitive with its own minimal parameters (one common local frame); the
problem is

.. math:: \min_{θ_1..θ_m} \sum_j \sum_i w_{ji}\, d_j(p_{ji}; θ_j)^2 \quad
          \text{s.t.}\; g(θ_1..θ_m) = 0,

solved by the Gauss–Newton SQP of :mod:`~tactile_opt.fitting.solvers` from the unconstrained
fits of the groups. The constraints are written as *regular* equalities on the centres
``C = (ρ + 1/κ) n`` and frame vectors ``(n, a, b)`` of the groups (e.g. "centre on the axis"
is ``(C_s − C_c)·n_c = (C_s − C_c)·b_c = 0``, not ``|(C_s − C_c) × a_c|² = 0``, whose
Jacobian vanishes at the solution).

================================== ======================================================
function                           constraints
================================== ======================================================
:func:`fit_sphere_tangent_cylinder` equal radius, sphere centre on the cylinder axis (3)
:func:`fit_coaxial_cylinders`       same axis line, radii free (4)
:func:`fit_intersecting_cylinders`  the two axis lines meet (1)
:func:`fit_plane_perpendicular`     plane normal parallel to the cylinder axis (2)
:func:`fit_cylinder_coaxial_cone`   cone axis on the cylinder axis (4): a reducer's sharp edge
:func:`fit_cylinder_tangent_torus`  tube radius = cylinder radius, cylinder axis tangent to
                                    the torus centre circle (4): an elbow's end
:func:`fit_elbow`                   both legs of a bend tangent to it (8): a whole elbow
:func:`fit_reducer`                 both pipes coaxial with the taper between them (8): a
                                    whole concentric reducer
:func:`fit_eccentric_reducer`       parallel pipes tangent along a line that the taper
                                    between them holds as a generatrix (7): a whole
                                    eccentric reducer (flat on one side)
================================== ======================================================

The constraint expressions are :mod:`~tactile_opt.fitting.joint_constraints`.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_points, as_positive, frozen
from tactile_opt.errors import ConvergenceError, InvalidInputError
from tactile_opt.fitting._casadi import casadi_module, quiet_options
from tactile_opt.fitting.joint_constraints import CONSTRAINTS, Constraint
from tactile_opt.fitting.nls import fit, minimal_covariance, prepare_points
from tactile_opt.fitting.parameterisations import (
    LocalFrame,
    kind_spec,
    local_frame,
    minimal_from_primitive,
    primitive_from_minimal,
)
from tactile_opt.fitting.residuals import distance_expr
from tactile_opt.fitting.result import natural_covariance
from tactile_opt.fitting.solvers import LEVENBERG, MAX_ITER, bucket_size, solve_succeeded
from tactile_opt.geometry import Cone, Cylinder, Plane, Primitive, Sphere, Torus

__all__ = [
    "CONSTRAINTS",
    "ConstrainedFitResult",
    "fit_coaxial_cylinders",
    "fit_cylinder_coaxial_cone",
    "fit_cylinder_tangent_torus",
    "fit_eccentric_reducer",
    "fit_elbow",
    "fit_intersecting_cylinders",
    "fit_plane_perpendicular",
    "fit_reducer",
    "fit_sphere_tangent_cylinder",
]


#: Constraint residual (local units) above which a joint fit is not called converged.
FEASIBILITY_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class ConstrainedFitResult:
    """Outcome of a constrained joint fit.

    Attributes
    ----------
    primitives : tuple of Primitive
        One fitted primitive per point group, in the order of the arguments.
    residuals : tuple of (N_j,) ndarray
        Signed geometric distances of each group to its primitive [m].
    rms : float
        RMS of all residuals [m].
    cost : float
        ``Σ w r²`` over all groups [m²].
    constraint_residual : float
        ``max |g|`` at the solution (local units: lengths divided by the frame scale,
        dot products of unit vectors).
    covariances : tuple of ndarray
        Covariance of each ``primitive.to_params()`` under the constraints [m, rad] (noise
        ``sigma`` or estimated with ``N − (dof − n_constraints)`` degrees of freedom).
    sigma : float
        Noise level used for the covariances [m].
    converged : bool
    status : str
    iterations : int
    solve_time : float
        Wall time including the unconstrained initial fits [s].
    """

    primitives: tuple[Primitive, ...]
    residuals: tuple[FloatArray, ...]
    rms: float
    cost: float
    constraint_residual: float
    covariances: tuple[FloatArray, ...]
    sigma: float
    converged: bool
    status: str
    iterations: int
    solve_time: float

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "residuals", tuple(frozen(np.array(r, dtype=float)) for r in self.residuals)
        )
        object.__setattr__(
            self, "covariances", tuple(frozen(np.array(c, dtype=float)) for c in self.covariances)
        )


@dataclass(frozen=True, eq=False)
class _Joint:
    solver: Any
    residual: Any
    jacobian: Any
    gfun: Any
    gjac: Any
    offsets: tuple[int, ...]
    buckets: tuple[int, ...]
    nlp: dict[str, Any]


@functools.cache
def _exact_solver(name: str, buckets: tuple[int, ...]) -> Any:
    """Ipopt on the joint fit ``name`` with the exact Hessian (built on first need)."""
    ca = casadi_module()
    opts = quiet_options("ipopt")
    opts["ipopt"] = {**opts["ipopt"], "tol": 1e-14, "max_iter": MAX_ITER}
    tag = "cfit_exact_" + name.replace("-", "_")
    return ca.nlpsol(tag, "ipopt", _joint(name, buckets).nlp, opts)


@functools.cache
def _joint(name: str, buckets: tuple[int, ...]) -> _Joint:
    ca = casadi_module()
    con = CONSTRAINTS[name]
    dofs = [kind_spec(k).dof for k in con.kinds]
    offsets = tuple(int(x) for x in np.cumsum([0, *dofs]))
    x = ca.SX.sym("x", offsets[-1])
    p = ca.SX.sym("p", sum(4 * b + 9 for b in buckets))
    ths, r0s, ds, ws = [], [], [], []
    at = 0
    for j, (kind, b) in enumerate(zip(con.kinds, buckets, strict=True)):
        th = x[offsets[j] : offsets[j + 1]]
        pts = ca.reshape(p[at : at + 3 * b], b, 3)
        w = p[at + 3 * b : at + 4 * b]
        r0 = ca.reshape(p[at + 4 * b : at + 4 * b + 9], 3, 3)
        at += 4 * b + 9
        ths.append(th)
        r0s.append(r0)
        ds.append(distance_expr(kind, th, r0, pts))
        ws.append(w)
    d = ca.vertcat(*ds)
    w = ca.vertcat(*ws)
    g = con.expr(ths, r0s)
    jac = ca.jacobian(d, x)
    f = ca.dot(w, d * d)
    lam_f = ca.SX.sym("lam_f")
    lam_g = ca.SX.sym("lam_g", con.n_eq)
    wj = jac * (w @ ca.SX.ones(1, x.shape[0]))
    hess = 2.0 * (jac.T @ wj) + LEVENBERG * ca.SX.eye(x.shape[0])
    # Gauss–Newton on the objective, exact curvature of the constraints (it matters: without
    # it the SQP converges only linearly and stalls short of the dual tolerance)
    hess_g, _ = ca.hessian(ca.dot(lam_g, g), x)
    hess_fn = ca.Function("gn_hess", [x, p, lam_f, lam_g], [lam_f * hess + hess_g])
    opts = quiet_options(
        "sqpmethod", hess_lag=hess_fn, max_iter=MAX_ITER, tol_du=1e-12, tol_pr=1e-12
    )
    nlp = {"x": x, "p": p, "f": f, "g": g}
    solver = ca.nlpsol("cfit_" + name.replace("-", "_"), "sqpmethod", nlp, opts)
    return _Joint(
        solver,
        ca.Function("c_res", [x, p], [d]),
        ca.Function("c_jac", [x, p], [jac]),
        ca.Function("c_g", [x, p], [g]),
        ca.Function("c_gjac", [x, p], [ca.jacobian(g, x)]),
        offsets,
        buckets,
        nlp,
    )


def _pack(local: FloatArray, w: FloatArray, r0: FloatArray, bucket: int) -> FloatArray:
    n = local.shape[0]
    pts = np.empty((bucket, 3))
    pts[:n] = local
    pts[n:] = local[0]
    ww = np.zeros(bucket)
    ww[:n] = w
    return np.concatenate([pts.ravel(order="F"), ww, r0.ravel(order="F")])


@dataclass(frozen=True, eq=False)
class _Problem:
    """A joint fit set up for the solver: the groups in one local frame, packed parameters."""

    name: str
    con: Constraint
    counts: tuple[int, ...]
    frame: LocalFrame
    starts: tuple[tuple[FloatArray, FloatArray], ...]
    joint: _Joint
    p: FloatArray
    x0: FloatArray
    weights: FloatArray  # (Σ buckets,) 0 on padding rows


def _problem(
    name: str, groups: Sequence[ArrayLike], initial: Sequence[Primitive] | None
) -> _Problem:
    """Validate the groups, choose the frame and the starts, build (cached) and pack."""
    con = CONSTRAINTS[name]
    if len(groups) != len(con.kinds):
        raise InvalidInputError(f"{name} needs {len(con.kinds)} point groups, got {len(groups)}")
    preps = [prepare_points(as_points(g, f"points of group {j}"), k) for j, (g, k) in
             enumerate(zip(groups, con.kinds, strict=True))]
    all_pts = np.vstack([pp.points for pp in preps])
    frame: LocalFrame = local_frame(all_pts, np.ones(len(all_pts)))
    if initial is None:
        initial = [fit(pp.points, k).primitive for pp, k in zip(preps, con.kinds, strict=True)]
    elif len(initial) != len(con.kinds):
        raise InvalidInputError(
            f"{name} needs {len(con.kinds)} initial primitives, got {len(initial)}"
        )
    starts = tuple(minimal_from_primitive(prim, frame, k) for prim, k in
                   zip(initial, con.kinds, strict=True))
    buckets = tuple(bucket_size(pp.points.shape[0]) for pp in preps)
    packed = [
        _pack(frame.to_local(pp.points), pp.weights, st[1], b)
        for pp, st, b in zip(preps, starts, buckets, strict=True)
    ]
    weights = np.concatenate([pk[3 * b : 4 * b] for pk, b in zip(packed, buckets, strict=True)])
    return _Problem(
        name, con, tuple(pp.points.shape[0] for pp in preps), frame, starts,
        _joint(name, buckets), np.concatenate(packed),
        np.concatenate([st[0] for st in starts]), weights,
    )


def _manifold_covariance(
    pb: _Problem, x: FloatArray, sigma: float
) -> tuple[FloatArray, bool]:
    """Covariance of the stacked minimal vector on the constraint manifold,
    ``Z (Zᵀ Jᵀ W J Z)⁻¹ Zᵀ σ²`` with ``Z`` a null-space basis of ``∂g/∂x`` (local units); all
    ``inf`` and False when the solve diverged or the problem is singular."""
    joint, n_eq = pb.joint, pb.con.n_eq
    jac_all = np.asarray(joint.jacobian(x, pb.p), dtype=float)
    gj = np.atleast_2d(np.asarray(joint.gjac(x, pb.p), dtype=float))
    live = pb.weights > 0  # padding rows (weight 0) carry no information
    if not (np.all(np.isfinite(gj)) and np.all(np.isfinite(jac_all[live]))):
        return np.full((x.size, x.size), np.inf), False  # no NaN warnings from the products
    _, _, vt = np.linalg.svd(gj)
    z = vt[n_eq:].T
    reduced, ok = minimal_covariance(jac_all[live] @ z, pb.weights[live], sigma / pb.frame.scale)
    return (z @ reduced @ z.T if ok else np.full((x.size, x.size), np.inf)), ok


def _split(
    pb: _Problem, x: FloatArray, res_all: FloatArray, full: FloatArray
) -> tuple[list[Primitive], list[FloatArray], list[FloatArray]]:
    """Per group: the primitive, its residuals [m] and its natural-parameter covariance."""
    prims, residuals, covs = [], [], []
    start_row = 0
    for j, kind in enumerate(pb.con.kinds):
        sl = slice(pb.joint.offsets[j], pb.joint.offsets[j + 1])
        th, r0 = x[sl], pb.starts[j][1]
        prims.append(primitive_from_minimal(kind, th, r0, pb.frame))
        residuals.append(res_all[start_row : start_row + pb.counts[j]])
        start_row += pb.joint.buckets[j]
        covs.append(natural_covariance(kind, th, r0, pb.frame, full[sl, sl]))
    return prims, residuals, covs


def _constrained_fit(
    name: str,
    groups: Sequence[ArrayLike],
    sigma: float | None,
    initial: Sequence[Primitive] | None,
    strict: bool,
) -> ConstrainedFitResult:
    """The joint fit ``name``; a solve stopped by the iteration limit is restarted once from
    its last iterate (new frames: the rotation parameters grow along a long path and slow the
    SQP down; from the re-based start it converges in a few steps), and one still not
    converged is solved again by Ipopt with the exact Hessian of the Lagrangian (the
    Gauss–Newton SQP can stall infeasible near a bend's tangency even from the true
    primitives, where the exact Hessian converges in a few steps; it can also diverge, and a
    restart from its last iterate then fails to build a primitive: the exact solve starts
    from ``initial`` all the same)."""
    if sigma is not None:
        sigma = as_positive(sigma, "sigma")
    result = _solve(name, groups, sigma, initial)
    if not result.converged and "Maximum_Iterations" in result.status:
        try:
            result = _again(result, _solve(name, groups, sigma, result.primitives))
        except InvalidInputError:  # diverged: the restart's iterate is no primitive at all
            pass
    if not result.converged:
        result = _again(result, _solve(name, groups, sigma, initial, exact=True))
    if strict and not result.converged:
        raise ConvergenceError(f"{name} fit did not converge: {result.status}")
    return result


def _again(first: ConstrainedFitResult, again: ConstrainedFitResult) -> ConstrainedFitResult:
    """The restarted solve ``again``, with the work of both counted."""
    return dataclasses.replace(
        again,
        iterations=first.iterations + again.iterations,
        solve_time=first.solve_time + again.solve_time,
    )


def _solve(
    name: str,
    groups: Sequence[ArrayLike],
    sigma: float | None,
    initial: Sequence[Primitive] | None,
    *,
    exact: bool = False,
) -> ConstrainedFitResult:
    """One solve of the joint fit ``name`` from ``initial`` (the groups' own fits if None):
    the Gauss–Newton SQP, or Ipopt with the exact Hessian if ``exact``; ``sigma`` None:
    estimated from the residuals."""
    t0 = time.perf_counter()
    pb = _problem(name, groups, initial)
    zeros = np.zeros(pb.con.n_eq)
    solver = _exact_solver(name, pb.joint.buckets) if exact else pb.joint.solver
    sol = solver(x0=pb.x0, p=pb.p, lbg=zeros, ubg=zeros)
    stats = solver.stats()
    x = np.asarray(sol["x"], dtype=float).ravel()
    g = np.asarray(pb.joint.gfun(x, pb.p), dtype=float).ravel()
    res_all = np.asarray(pb.joint.residual(x, pb.p), dtype=float).ravel() * pb.frame.scale
    cost = float(pb.weights @ (res_all * res_all))
    live = int(np.count_nonzero(pb.weights > 0))
    dof = x.size - pb.con.n_eq
    if sigma is None:
        sigma = float(np.sqrt(cost / (live - dof))) if live > dof else float("nan")
    full, ok = _manifold_covariance(pb, x, sigma)
    prims, residuals, covs = _split(pb, x, res_all, full)
    feasible = bool(np.max(np.abs(g)) < FEASIBILITY_TOL)
    converged = solve_succeeded(stats) and ok and feasible
    status = str(stats.get("return_status", "")) + ("" if feasible else "; infeasible")
    return ConstrainedFitResult(
        primitives=tuple(prims),
        residuals=tuple(residuals),
        rms=float(np.sqrt(cost / sum(pb.counts))),
        cost=cost,
        constraint_residual=float(np.max(np.abs(g))),
        covariances=tuple(covs),
        sigma=sigma,
        converged=converged,
        status=status,
        iterations=int(stats.get("iter_count", -1)),
        solve_time=time.perf_counter() - t0,
    )


def fit_sphere_tangent_cylinder(
    sphere_points: ArrayLike,
    cylinder_points: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Sphere, Cylinder] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """A sphere and a cylinder of equal radius with the sphere's centre on the axis (a
    hemispherical end of a bore). Returns primitives ``(Sphere, Cylinder)``.

    Parameters
    ----------
    sphere_points, cylinder_points : (N_j, 3) array_like
        Touches on each surface [m].
    sigma : float, optional
        Noise standard deviation [m] (estimated if omitted).
    initial : (Sphere, Cylinder), optional
        Starting primitives; the unconstrained fits otherwise.
    strict : bool
        Raise :class:`~tactile_opt.errors.ConvergenceError` if the solver fails.
    """
    return _constrained_fit(
        "sphere-tangent-cylinder", (sphere_points, cylinder_points), sigma, initial, strict
    )


def fit_coaxial_cylinders(
    points_a: ArrayLike,
    points_b: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Cylinder, Cylinder] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """Two cylinders on one axis line, each with its own radius (a step in a bore)."""
    return _constrained_fit("coaxial-cylinders", (points_a, points_b), sigma, initial, strict)


def fit_intersecting_cylinders(
    points_a: ArrayLike,
    points_b: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Cylinder, Cylinder] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """Two cylinders whose axis lines intersect (the junction of two bores)."""
    return _constrained_fit(
        "intersecting-cylinders", (points_a, points_b), sigma, initial, strict
    )


def fit_plane_perpendicular(
    plane_points: ArrayLike,
    cylinder_points: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Plane, Cylinder] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """A plane whose normal is parallel to a cylinder's axis (the flat end of a bore)."""
    return _constrained_fit(
        "plane-perpendicular-cylinder", (plane_points, cylinder_points), sigma, initial, strict
    )


def fit_cylinder_coaxial_cone(
    cylinder_points: ArrayLike,
    cone_points: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Cylinder, Cone] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """A cylinder and a cone on one axis line, radius and half-angle free (a reducer's
    straight end and its taper meeting at a sharp edge, the circle where the cone's radius
    is the cylinder's: :func:`~tactile_opt.segmentation.joints.coaxial_edge`). Returns
    primitives ``(Cylinder, Cone)``; arguments as :func:`fit_sphere_tangent_cylinder`."""
    return _constrained_fit(
        "cylinder-coaxial-cone", (cylinder_points, cone_points), sigma, initial, strict
    )


def fit_cylinder_tangent_torus(
    cylinder_points: ArrayLike,
    torus_points: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Cylinder, Torus] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """A straight pipe joined tangentially to a bend (an elbow's end): the torus's tube
    radius is the cylinder's and the cylinder's axis is tangent to the torus's centre circle.
    Returns primitives ``(Cylinder, Torus)``; arguments as
    :func:`fit_sphere_tangent_cylinder`."""
    return _constrained_fit(
        "cylinder-tangent-torus", (cylinder_points, torus_points), sigma, initial, strict
    )


def fit_elbow(
    first_leg_points: ArrayLike,
    bend_points: ArrayLike,
    second_leg_points: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Cylinder, Torus, Cylinder] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """A whole elbow: two straight legs, each tangent to the bend between them
    (:func:`fit_cylinder_tangent_torus` at both ends, one torus). Returns primitives
    ``(Cylinder, Torus, Cylinder)``; arguments as :func:`fit_sphere_tangent_cylinder`."""
    return _constrained_fit(
        "elbow", (first_leg_points, bend_points, second_leg_points), sigma, initial, strict
    )


def fit_reducer(
    first_pipe_points: ArrayLike,
    taper_points: ArrayLike,
    second_pipe_points: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Cylinder, Cone, Cylinder] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """A whole concentric reducer: two pipes on the axis line of the taper between them
    (:func:`fit_cylinder_coaxial_cone` at both edges, one cone). Returns primitives
    ``(Cylinder, Cone, Cylinder)``; arguments as :func:`fit_sphere_tangent_cylinder`."""
    return _constrained_fit(
        "reducer", (first_pipe_points, taper_points, second_pipe_points), sigma, initial, strict
    )


def fit_eccentric_reducer(
    first_pipe_points: ArrayLike,
    taper_points: ArrayLike,
    second_pipe_points: ArrayLike,
    *,
    sigma: float | None = None,
    initial: tuple[Cylinder, Cone, Cylinder] | None = None,
    strict: bool = False,
) -> ConstrainedFitResult:
    """A whole eccentric reducer (flat on one side): two parallel pipes internally tangent
    along a line, and the taper between them a right circular cone that holds that line as a
    generatrix, its axis in the plane of the line and the pipes' axes (the constraint
    ``eccentric-reducer`` of :mod:`~tactile_opt.fitting.joint_constraints`). Returns
    primitives ``(Cylinder, Cone, Cylinder)``; arguments as
    :func:`fit_sphere_tangent_cylinder`."""
    return _constrained_fit(
        "eccentric-reducer", (first_pipe_points, taper_points, second_pipe_points), sigma,
        initial, strict,
    )
