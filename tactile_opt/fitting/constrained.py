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
================================== ======================================================
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_points, as_positive, frozen
from tactile_opt.errors import ConvergenceError, InvalidInputError
from tactile_opt.fitting._casadi import casadi_module, quiet_options
from tactile_opt.fitting.nls import fit, minimal_covariance, prepare_points
from tactile_opt.fitting.parameterisations import (
    LocalFrame,
    kind_spec,
    local_frame,
    minimal_from_primitive,
    primitive_from_minimal,
)
from tactile_opt.fitting.residuals import distance_expr, frame_columns
from tactile_opt.fitting.result import natural_covariance
from tactile_opt.fitting.solvers import LEVENBERG, MAX_ITER, bucket_size, solve_succeeded
from tactile_opt.geometry import Cylinder, Plane, Primitive, Sphere

__all__ = [
    "CONSTRAINTS",
    "ConstrainedFitResult",
    "fit_coaxial_cylinders",
    "fit_intersecting_cylinders",
    "fit_plane_perpendicular",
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


# -- constraint expressions (SX) -------------------------------------------------------------
def _centre(kind: str, theta: Any, r0: Any) -> tuple[Any, Any]:
    """Centre ``(ρ + 1/κ) n`` and frame (3 × 3) of a sphere / cylinder minimal vector."""
    rot = frame_columns(kind, theta, r0)
    kappa = theta[kind_spec(kind).curvature_index]
    return (theta[0] + 1.0 / kappa) * rot[:, 0], rot


def _tangent(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    ca = casadi_module()
    cs, _ = _centre("sphere", th[0], r0[0])
    cc, rc = _centre("cylinder", th[1], r0[1])
    diff = cs - cc
    return ca.vertcat(th[0][3] - th[1][4], ca.dot(diff, rc[:, 0]), ca.dot(diff, rc[:, 2]))


def _coaxial(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    ca = casadi_module()
    c1, f1 = _centre("cylinder", th[0], r0[0])
    c2, f2 = _centre("cylinder", th[1], r0[1])
    a2, diff = f2[:, 1], c2 - c1
    return ca.vertcat(
        ca.dot(a2, f1[:, 0]), ca.dot(a2, f1[:, 2]), ca.dot(diff, f1[:, 0]), ca.dot(diff, f1[:, 2])
    )


def _intersecting(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    ca = casadi_module()
    c1, f1 = _centre("cylinder", th[0], r0[0])
    c2, f2 = _centre("cylinder", th[1], r0[1])
    return ca.dot(c2 - c1, ca.cross(f1[:, 1], f2[:, 1]))


def _perpendicular(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    ca = casadi_module()
    n_p = frame_columns("plane", th[0], r0[0])[:, 0]
    _, fc = _centre("cylinder", th[1], r0[1])
    return ca.vertcat(ca.dot(n_p, fc[:, 0]), ca.dot(n_p, fc[:, 2]))


@dataclass(frozen=True)
class _Constraint:
    kinds: tuple[str, ...]
    n_eq: int
    expr: Callable[[Sequence[Any], Sequence[Any]], Any]


#: The constrained problems by name.
CONSTRAINTS: dict[str, _Constraint] = {
    "sphere-tangent-cylinder": _Constraint(("sphere", "cylinder"), 3, _tangent),
    "coaxial-cylinders": _Constraint(("cylinder", "cylinder"), 4, _coaxial),
    "intersecting-cylinders": _Constraint(("cylinder", "cylinder"), 1, _intersecting),
    "plane-perpendicular-cylinder": _Constraint(("plane", "cylinder"), 2, _perpendicular),
}


@dataclass(frozen=True, eq=False)
class _Joint:
    solver: Any
    residual: Any
    jacobian: Any
    gfun: Any
    gjac: Any
    offsets: tuple[int, ...]
    buckets: tuple[int, ...]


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
    )


def _pack(local: FloatArray, w: FloatArray, r0: FloatArray, bucket: int) -> FloatArray:
    n = local.shape[0]
    pts = np.empty((bucket, 3))
    pts[:n] = local
    pts[n:] = local[0]
    ww = np.zeros(bucket)
    ww[:n] = w
    return np.concatenate([pts.ravel(order="F"), ww, r0.ravel(order="F")])


def _constrained_fit(
    name: str,
    groups: Sequence[ArrayLike],
    sigma: float | None,
    initial: Sequence[Primitive] | None,
    strict: bool,
) -> ConstrainedFitResult:
    t0 = time.perf_counter()
    con = CONSTRAINTS[name]
    if sigma is not None:
        sigma = as_positive(sigma, "sigma")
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
    starts = [minimal_from_primitive(prim, frame, k) for prim, k in
              zip(initial, con.kinds, strict=True)]
    buckets = tuple(bucket_size(pp.points.shape[0]) for pp in preps)
    joint = _joint(name, buckets)
    locs = [frame.to_local(pp.points) for pp in preps]
    p = np.concatenate([
        _pack(loc, pp.weights, st[1], b)
        for loc, pp, st, b in zip(locs, preps, starts, buckets, strict=True)
    ])
    x0 = np.concatenate([st[0] for st in starts])
    zeros = np.zeros(con.n_eq)
    sol = joint.solver(x0=x0, p=p, lbg=zeros, ubg=zeros)
    stats = joint.solver.stats()
    x = np.asarray(sol["x"], dtype=float).ravel()
    g = np.asarray(joint.gfun(x, p), dtype=float).ravel()
    counts = [pp.points.shape[0] for pp in preps]
    res_all = np.asarray(joint.residual(x, p), dtype=float).ravel() * frame.scale
    jac_all = np.asarray(joint.jacobian(x, p), dtype=float)
    w_all = np.concatenate([_pack(loc, pp.weights, np.eye(3), b)[3 * b : 4 * b]
                            for loc, pp, b in zip(locs, preps, buckets, strict=True)])
    cost = float(w_all @ (res_all * res_all))
    live = int(np.count_nonzero(w_all > 0))
    dof = x.size - con.n_eq
    if sigma is None:
        sigma = float(np.sqrt(cost / (live - dof))) if live > dof else float("nan")
    # covariance on the constraint manifold: Z (Zᵀ A Z)⁻¹ Zᵀ, Z a null-space basis of ∂g/∂x
    gj = np.atleast_2d(np.asarray(joint.gjac(x, p), dtype=float))
    live_rows = w_all > 0
    if np.all(np.isfinite(gj)) and np.all(np.isfinite(jac_all[live_rows])):
        _, _, vt = np.linalg.svd(gj)
        z = vt[con.n_eq :].T
        # padding rows (weight 0) carry no information; leave them out of the product
        reduced, ok = minimal_covariance(
            jac_all[live_rows] @ z, w_all[live_rows], sigma / frame.scale
        )
    else:  # a diverged solve: no covariance (and no NaN warnings from the products)
        z, reduced, ok = np.eye(x.size), np.empty((0, 0)), False
    full = z @ reduced @ z.T if ok else np.full((x.size, x.size), np.inf)
    prims, residuals, covs = [], [], []
    start_row = 0
    for j, (kind, b) in enumerate(zip(con.kinds, buckets, strict=True)):
        th = x[joint.offsets[j] : joint.offsets[j + 1]]
        r0 = starts[j][1]
        prims.append(primitive_from_minimal(kind, th, r0, frame))
        residuals.append(res_all[start_row : start_row + counts[j]])
        start_row += b
        sl = slice(joint.offsets[j], joint.offsets[j + 1])
        block = full[sl, sl]
        covs.append(natural_covariance(kind, th, r0, frame, block))
    n_live = sum(counts)
    feasible = bool(np.max(np.abs(g)) < FEASIBILITY_TOL)
    converged = solve_succeeded(stats) and ok and feasible
    status = str(stats.get("return_status", "")) + ("" if feasible else "; infeasible")
    result = ConstrainedFitResult(
        primitives=tuple(prims),
        residuals=tuple(residuals),
        rms=float(np.sqrt(cost / n_live)),
        cost=cost,
        constraint_residual=float(np.max(np.abs(g))),
        covariances=tuple(covs),
        sigma=sigma,
        converged=converged,
        status=status,
        iterations=int(stats.get("iter_count", -1)),
        solve_time=time.perf_counter() - t0,
    )
    if strict and not converged:
        raise ConvergenceError(f"{name} fit did not converge: {status}")
    return result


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
