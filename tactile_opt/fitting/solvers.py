"""Cached CasADi solvers for the unconstrained geometric fits.

One ``nlpsol`` is built per ``(kind, bucket, method)`` and re-solved: the local points, their
weights and the reference rotation are *parameters*, so a fit of any point count up to the
bucket size reuses the same solver by padding with zero-weight copies of a real point.
The objective is ``Σ w_i d_i²`` (written as a dot product: zero weights through ``√w`` would
give NaN derivatives).

Methods
-------
``"gauss-newton"`` (default)
    ``sqpmethod`` with the ``qrqp`` QP solver and the Gauss–Newton Hessian ``2 JᵀWJ`` (full
    symmetric, plus a tiny Levenberg term) supplied as ``hess_lag``. Measured on this machine
    (``benchmarks/bench_fitting.py``) it is several times faster than IPOPT per warm fit and
    converges from the same starts; the exact-Hessian SQP was unreliable in the feasibility
    probe (indefinite Hessians far from the optimum), which Gauss–Newton avoids by construction.
``"ipopt"``
    IPOPT with the exact Hessian, kept as a cross-check.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.errors import UnknownNameError
from tactile_opt.fitting._casadi import casadi_module, quiet_options
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.fitting.residuals import distance_expr

__all__ = [
    "METHODS",
    "CompiledFit",
    "SolveOutput",
    "bucket_size",
    "compiled_fit",
    "solve_succeeded",
]

#: Solver methods by name.
METHODS = ("gauss-newton", "ipopt")
#: Smallest padded problem size; buckets double from here.
MIN_BUCKET = 8
#: Levenberg regularisation added to the Gauss–Newton Hessian (local units, relative to JᵀWJ ~ N).
LEVENBERG = 1e-12
#: Iteration cap of a single solve.
MAX_ITER = 100


def bucket_size(n: int) -> int:
    """The padded size used for ``n`` points: the smallest ``8·2^k >= n``."""
    size = MIN_BUCKET
    while size < n:
        size *= 2
    return size


@dataclass(frozen=True)
class SolveOutput:
    """Raw outcome of one solve (local units)."""

    theta: FloatArray  # (dof,)
    cost: float  # Σ w d² in local units
    success: bool
    status: str
    iterations: int


@dataclass(frozen=True, eq=False)
class CompiledFit:
    """A built solver plus the residual and Jacobian functions of one ``(kind, bucket)``."""

    kind: str
    bucket: int
    method: str
    solver: Any  # casadi.Function (nlpsol)
    residual: Any  # casadi.Function (theta, p) -> (bucket, 1)
    jacobian: Any  # casadi.Function (theta, p) -> (bucket, dof)
    cost: Any  # casadi.Function (theta, p) -> Σ w d² (1, 1)
    normal_equations: Any  # casadi.Function (theta, p) -> (Σ w d², JᵀWJ (dof, dof), JᵀWd (dof,))

    @staticmethod
    def pack(
        local_points: FloatArray, weights: FloatArray, r0: FloatArray, bucket: int
    ) -> FloatArray:
        """Parameter vector ``[vec(pts), w, vec(R0)]`` padded to ``bucket`` points."""
        n = local_points.shape[0]
        pts = np.empty((bucket, 3))
        pts[:n] = local_points
        pts[n:] = local_points[int(np.argmax(weights > 0))]
        w = np.zeros(bucket)
        w[:n] = weights
        return np.concatenate([pts.ravel(order="F"), w, r0.ravel(order="F")])

    def solve(self, theta0: FloatArray, p: FloatArray) -> SolveOutput:
        """Solve from ``theta0`` with packed parameters ``p``."""
        sol = self.solver(x0=theta0, p=p)
        stats = self.solver.stats()
        theta = np.asarray(sol["x"], dtype=float).ravel()
        cost = float(sol["f"])
        status = str(stats.get("return_status", ""))
        ok = solve_succeeded(stats) and bool(np.all(np.isfinite(theta)))
        return SolveOutput(theta, cost, ok, status, int(stats.get("iter_count", -1)))

    def residuals(self, theta: FloatArray, p: FloatArray, n: int) -> FloatArray:
        """Signed local distances of the first ``n`` (real) points, shape (n,)."""
        return np.asarray(self.residual(theta, p), dtype=float).ravel()[:n]

    def jac(self, theta: FloatArray, p: FloatArray, n: int) -> FloatArray:
        """Jacobian of the first ``n`` residuals in local units, shape (n, dof)."""
        return np.asarray(self.jacobian(theta, p), dtype=float)[:n]

    # -- any number of points (linear in N) ---------------------------------------------------
    def values_all(
        self, theta: FloatArray, local_points: FloatArray, weights: FloatArray, r0: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Signed local distances (N,) and their Jacobian (N, dof) at any number of points:
        one call of the bucket functions when the points fit the bucket, else the vectorised
        single-point evaluation (:mod:`~tactile_opt.fitting.pointwise`), or the bucket
        functions chunk by chunk for a kind it cannot replay."""
        from tactile_opt.fitting.pointwise import pointwise

        n = local_points.shape[0]
        replay = pointwise(self.kind) if n > self.bucket else None
        if replay is not None:
            return replay.evaluate(theta, local_points, r0)
        d, jac = [], []
        for i in range(0, max(n, 1), self.bucket):
            m = min(self.bucket, n - i)
            p = self.pack(local_points[i : i + m], weights[i : i + m], r0, self.bucket)
            d.append(self.residuals(theta, p, m))
            jac.append(self.jac(theta, p, m))
        return np.concatenate(d), np.concatenate(jac, axis=0)


#: SQP statuses accepted as convergence. With a positive-definite (Gauss–Newton) Hessian a
#: vanishing QP step means the Lagrangian gradient vanishes: the iterate is a KKT point even
#: when rounding keeps the dual residual just above ``tol_du``. Feasibility is checked apart.
CONVERGED_STATUSES = ("Solve_Succeeded", "Search_Direction_Becomes_Too_Small")


def solve_succeeded(stats: dict[str, Any]) -> bool:
    """Whether a solver's ``stats()`` report convergence (see :data:`CONVERGED_STATUSES`)."""
    return bool(stats.get("success", False)) or stats.get("return_status") in CONVERGED_STATUSES


def _symbols(kind: str, bucket: int) -> tuple[Any, Any, Any, Any, Any]:
    ca = casadi_module()
    dof = kind_spec(kind).dof
    theta = ca.SX.sym("theta", dof)
    p = ca.SX.sym("p", 4 * bucket + 9)
    pts = ca.reshape(p[: 3 * bucket], bucket, 3)
    w = p[3 * bucket : 4 * bucket]
    r0 = ca.reshape(p[4 * bucket :], 3, 3)
    return theta, p, pts, w, r0


@functools.cache
def compiled_fit(kind: str, bucket: int, method: str = "gauss-newton") -> CompiledFit:
    """Build (once) the solver of ``kind`` for ``bucket`` padded points."""
    kind_spec(kind)
    if method not in METHODS:
        raise UnknownNameError("fit method", method, METHODS)
    ca = casadi_module()
    theta, p, pts, w, r0 = _symbols(kind, bucket)
    d = distance_expr(kind, theta, r0, pts)
    jac = ca.jacobian(d, theta)
    f = ca.dot(w, d * d)
    info = jac.T @ (jac * (w @ ca.SX.ones(1, theta.shape[0])))  # JᵀWJ
    nlp = {"x": theta, "p": p, "f": f}
    if method == "gauss-newton":
        lam_f = ca.SX.sym("lam_f")
        lam_g = ca.SX.sym("lam_g", 0)
        hess = 2.0 * info + LEVENBERG * ca.SX.eye(theta.shape[0])
        hess_fn = ca.Function("gn_hess", [theta, p, lam_f, lam_g], [lam_f * hess])
        opts = quiet_options(
            "sqpmethod",
            hess_lag=hess_fn,
            max_iter=MAX_ITER,
            tol_du=1e-12,
            tol_pr=1e-12,
            min_step_size=1e-14,
        )
        solver = ca.nlpsol(f"fit_{kind}_{bucket}", "sqpmethod", nlp, opts)
    else:
        opts = quiet_options("ipopt")
        opts["ipopt"] = {**opts["ipopt"], "tol": 1e-12, "max_iter": 200}
        solver = ca.nlpsol(f"fit_{kind}_{bucket}_ipopt", "ipopt", nlp, opts)
    residual = ca.Function(f"res_{kind}_{bucket}", [theta, p], [d])
    jacobian = ca.Function(f"jac_{kind}_{bucket}", [theta, p], [jac])
    cost = ca.Function(f"cost_{kind}_{bucket}", [theta, p], [f])
    normal = ca.Function(f"gn_{kind}_{bucket}", [theta, p], [f, info, jac.T @ (w * d)])
    return CompiledFit(kind, bucket, method, solver, residual, jacobian, cost, normal)
