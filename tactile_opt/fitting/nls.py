r"""Geometric least-squares fitting of one primitive: :func:`fit`.

The fit minimises the weighted sum of squared orthogonal distances

.. math:: \min_θ \; \sum_i w_i\, d(p_i; θ)^2

over the minimal parameters θ of :mod:`~tactile_opt.fitting.parameterisations`, with a cached
CasADi solver (:mod:`~tactile_opt.fitting.solvers`) started from automatic initial guesses
(:mod:`~tactile_opt.fitting.initialisation`) or from a previous fit.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_flag, as_length, as_points, as_weights
from tactile_opt.errors import (
    ConvergenceError,
    DegenerateError,
    InvalidInputError,
    TooFewPointsError,
)
from tactile_opt.fitting import initialisation as init
from tactile_opt.fitting.parameterisations import (
    LocalFrame,
    cayley,
    full_omega,
    kind_spec,
    local_frame,
    minimal_from_primitive,
    primitive_from_minimal,
)
from tactile_opt.fitting.result import FitResult
from tactile_opt.fitting.solvers import CompiledFit, SolveOutput, bucket_size, compiled_fit
from tactile_opt.geometry import Primitive

__all__ = ["PreparedPoints", "fit", "prepare_points"]

_log = logging.getLogger(__name__)

#: Relative singular-value threshold below which a point set is called collinear / coplanar.
DEGENERACY_RTOL = 1e-9
#: Cylinder axis-search starts refined after ranking by initial cost.
CYLINDER_REFINED = 4
#: Torus starts refined after ranking by initial cost.
TORUS_REFINED = 4


@dataclass(frozen=True, eq=False)
class PreparedPoints:
    """Validated points of one fit, in world and local coordinates."""

    points: FloatArray  # (N, 3) [m]
    weights: FloatArray  # (N,)
    frame: LocalFrame
    local: FloatArray  # (N, 3) local units


def _weights(weights: ArrayLike | None, n: int) -> FloatArray:
    return as_weights(weights, n)


def prepare_points(
    points: ArrayLike, kind: str, weights: ArrayLike | None = None
) -> PreparedPoints:
    """Validate the input of a ``kind`` fit and build its local frame.

    Raises
    ------
    InvalidInputError
        Wrong shape, non-finite values, mismatched or negative weights.
    TooFewPointsError
        Fewer (positively weighted) points than the kind's degrees of freedom.
    DegenerateError
        Coincident or collinear points (any kind), coplanar points (any kind but a plane).
    """
    spec = kind_spec(kind)
    pts = as_points(points)
    w = _weights(weights, pts.shape[0])
    live = int(np.count_nonzero(w > 0))
    if live < spec.dof:
        raise TooFewPointsError(
            f"a {kind} fit needs at least {spec.dof} points with positive weight, got {live}"
        )
    _, sd, _ = init.pca(pts[w > 0], w[w > 0])
    span = float(np.max(np.abs(pts))) + 1.0
    if sd[0] <= 1e-12 * span:
        raise DegenerateError(f"points are coincident; a {kind} is undetermined")
    if sd[1] <= DEGENERACY_RTOL * sd[0]:
        raise DegenerateError(f"points are collinear; a {kind} is undetermined")
    if kind != "plane" and sd[2] <= DEGENERACY_RTOL * sd[0]:
        raise DegenerateError(
            f"points are coplanar; a {kind} is undetermined (fit a plane instead)"
        )
    frame = local_frame(pts, w)
    return PreparedPoints(pts, w, frame, frame.to_local(pts))


def _recentre(kind: str, theta: FloatArray, r0: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Move the reference rotation to the solution so that ``ω = 0``."""
    spec = kind_spec(kind)
    new_r0 = r0 @ cayley(full_omega(spec, theta))
    out = theta.copy()
    start = 3 if kind == "torus" else 1
    out[start : start + sum(spec.omega_mask)] = 0.0
    return out, new_r0


@dataclass(frozen=True)
class _Candidate:
    out: SolveOutput
    r0: FloatArray
    primitive: Primitive | None
    note: str


def _solve_starts(
    cf: CompiledFit, prep: PreparedPoints, starts: list[tuple[FloatArray, FloatArray]]
) -> list[_Candidate]:
    cands = []
    for theta0, r0 in starts:
        p = cf.pack(prep.local, prep.weights, r0, cf.bucket)
        out = cf.solve(theta0, p)
        prim, note = None, ""
        if np.isfinite(out.cost):
            try:
                prim = primitive_from_minimal(cf.kind, out.theta, r0, prep.frame)
            except InvalidInputError as exc:  # e.g. a torus with r >= R
                note = f"invalid {cf.kind}: {exc}"
        cands.append(_Candidate(out, r0, prim, note))
    return cands


def _best(cands: list[_Candidate]) -> _Candidate | None:
    valid = [c for c in cands if c.primitive is not None]
    if not valid:
        return None
    # prefer converged solves, then the lowest cost
    return min(valid, key=lambda c: (not c.out.success, c.out.cost))


def _rank_by_cost(
    cf: CompiledFit, prep: PreparedPoints, starts: list[tuple[FloatArray, FloatArray]], keep: int
) -> list[tuple[FloatArray, FloatArray]]:
    costs = []
    n = prep.local.shape[0]
    for theta0, r0 in starts:
        r = cf.residuals(theta0, cf.pack(prep.local, prep.weights, r0, cf.bucket), n)
        costs.append(float(prep.weights @ (r * r)))
    order = np.argsort(np.where(np.isfinite(costs), costs, np.inf))
    return [starts[i] for i in order[:keep]]


def _auto_starts(
    kind: str, prep: PreparedPoints, method: str
) -> list[tuple[FloatArray, FloatArray]]:
    loc, w = prep.local, prep.weights
    if kind == "plane":
        return init.plane_starts(loc, w)
    if kind == "sphere":
        return init.sphere_starts(loc, w)
    cyl_fit = _compiled("cylinder", prep, method)
    cyl_starts = _rank_by_cost(cyl_fit, prep, init.cylinder_starts(loc, w), CYLINDER_REFINED)
    if kind == "cylinder":
        return cyl_starts
    cyl = _best(_solve_starts(cyl_fit, prep, cyl_starts))
    if cyl is None:  # pragma: no cover - the cylinder always yields a primitive
        raise ConvergenceError(f"{kind} initialisation: the cylinder pre-fit failed")
    theta_c, r0_c = _recentre("cylinder", cyl.out.theta, cyl.r0)
    if kind == "cone":
        return init.cone_starts(theta_c, r0_c)
    c = cyl.primitive
    foot = prep.frame.to_local(c.point[None, :])[0]  # type: ignore[union-attr]
    starts = init.torus_starts(foot, c.axis, c.radius / prep.frame.scale)  # type: ignore[union-attr]
    return _rank_by_cost(_compiled("torus", prep, method), prep, starts, TORUS_REFINED)


def _compiled(kind: str, prep: PreparedPoints, method: str) -> CompiledFit:
    return compiled_fit(kind, bucket_size(prep.local.shape[0]), method)


def _initial_start(
    kind: str, initial: FitResult | Primitive, frame: LocalFrame
) -> tuple[FloatArray, FloatArray]:
    prim = initial.primitive if isinstance(initial, FitResult) else initial
    if not isinstance(prim, Primitive):
        raise InvalidInputError(
            f"initial must be a FitResult or a Primitive, got {type(initial).__name__}"
        )
    return minimal_from_primitive(prim, frame, kind)


def fit(
    points: ArrayLike,
    kind: str,
    *,
    sigma: float | None = None,
    weights: ArrayLike | None = None,
    initial: FitResult | Primitive | None = None,
    strict: bool = False,
    method: str = "gauss-newton",
) -> FitResult:
    r"""Fit a primitive of ``kind`` to points by geometric least squares.

    Minimises ``Σ w_i d(p_i)²`` over the surface parameters, ``d`` the orthogonal distance.

    Parameters
    ----------
    points : (N, 3) array_like
        Touch points, world frame [m].
    kind : {"plane", "sphere", "cylinder", "cone", "torus"}
        Primitive kind.
    sigma : float, optional
        Noise standard deviation of a unit-weight point [m]; estimated from the residuals if
        omitted. Scales the covariance.
    weights : (N,) array_like, optional
        Non-negative weights (relative inverse variances; zero drops a point).
    initial : FitResult or Primitive, optional
        Warm start (same kind; a cylinder may start a cone). If its solve fails, the automatic
        initialisation is tried too (noted in ``status``).
    strict : bool
        Raise :class:`~tactile_opt.errors.ConvergenceError` instead of returning an
        unconverged result.
    method : {"gauss-newton", "ipopt"}
        Solver (see :mod:`~tactile_opt.fitting.solvers`).

    Returns
    -------
    FitResult

    Raises
    ------
    UnknownNameError, InvalidInputError, TooFewPointsError, DegenerateError
        Bad input (see :func:`prepare_points`).
    ConvergenceError
        ``strict`` and the solver failed, or no start produced a valid primitive.

    Examples
    --------
    >>> import numpy as np
    >>> from tactile_opt.geometry import Sphere
    >>> pts = Sphere([0, 0, 0], 0.1).sample(np.random.default_rng(0), 20, cap_angle=0.9)
    >>> round(fit(pts, "sphere").primitive.radius, 6)
    0.1
    """
    t_start = time.perf_counter()
    prep = prepare_points(points, kind, weights)
    if sigma is not None:
        sigma = as_length(sigma, "sigma")
    strict = as_flag(strict, "strict")
    cf = _compiled(kind, prep, method)
    notes: list[str] = []
    cands: list[_Candidate] = []
    if initial is not None:
        cands = _solve_starts(cf, prep, [_initial_start(kind, initial, prep.frame)])
        if not cands[0].out.success or cands[0].primitive is None:
            notes.append("warm start failed; re-initialised")
            cands += _solve_starts(cf, prep, _auto_starts(kind, prep, method))
    else:
        cands = _solve_starts(cf, prep, _auto_starts(kind, prep, method))
    best = _best(cands)
    if best is None:
        reasons = "; ".join(sorted({c.note for c in cands if c.note})) or "non-finite cost"
        raise ConvergenceError(
            f"{kind} fit found no valid {kind} from {len(cands)} starts: {reasons}"
        )
    result = _make_result(kind, cf, prep, best, sigma, notes, len(cands), t_start)
    if strict and not result.converged:
        raise ConvergenceError(f"{kind} fit did not converge: {result.status}")
    if not result.converged:
        _log.debug("%s fit did not converge: %s", kind, result.status)
    return result


def minimal_covariance(
    jac: FloatArray, weights: FloatArray, sigma_local: float
) -> tuple[FloatArray, bool]:
    """``σ² (JᵀWJ)⁻¹`` (local units) and whether the information matrix was invertible."""
    if not (np.all(np.isfinite(jac)) and np.isfinite(sigma_local)):
        return np.full((jac.shape[1], jac.shape[1]), np.inf), False
    info = jac.T @ (jac * weights[:, None])
    try:
        cond = np.linalg.cond(info)
        if not np.isfinite(cond) or cond > 1e14:
            raise np.linalg.LinAlgError
        return sigma_local**2 * np.linalg.inv(info), True
    except np.linalg.LinAlgError:
        return np.full(info.shape, np.inf), False


def _make_result(
    kind: str,
    cf: CompiledFit,
    prep: PreparedPoints,
    best: _Candidate,
    sigma: float | None,
    notes: list[str],
    n_starts: int,
    t_start: float,
) -> FitResult:
    spec = kind_spec(kind)
    theta, r0 = _recentre(kind, best.out.theta, best.r0)
    p = cf.pack(prep.local, prep.weights, r0, cf.bucket)
    n = prep.local.shape[0]
    scale = prep.frame.scale
    res = cf.residuals(theta, p, n) * scale
    w = prep.weights
    cost = float(w @ (res * res))
    live = int(np.count_nonzero(w > 0))
    estimated = sigma is None
    if estimated:
        sigma = float(np.sqrt(cost / (live - spec.dof))) if live > spec.dof else float("nan")
    assert sigma is not None
    cov, ok = minimal_covariance(cf.jac(theta, p, n), w, sigma / scale)
    if not ok:
        notes.append("singular information matrix (covariance is inf)")
    kappa_idx = {"sphere": 3, "cylinder": 4, "cone": 4}.get(kind)
    if kappa_idx is not None and abs(theta[kappa_idx]) < 1e-9:
        notes.append("curvature ~ 0: the surface is flat (radius clamped)")
    if kind == "cone" and abs(theta[5]) < 1e-9:
        notes.append("half-angle ~ 0: the cone is a cylinder (apex clamped)")
    status = "; ".join([best.out.status, *notes])
    return FitResult(
        kind=kind,
        primitive=best.primitive,  # type: ignore[arg-type]
        residuals=res,
        rms=float(np.sqrt(cost / np.sum(w))),
        cost=cost,
        sigma=sigma,
        sigma_estimated=estimated,
        minimal_params=theta,
        minimal_covariance=cov,
        converged=best.out.success and ok,
        status=status,
        iterations=best.out.iterations,
        solve_time=time.perf_counter() - t_start,
        n_starts=n_starts,
        frame=prep.frame,
        reference=r0,
    )
