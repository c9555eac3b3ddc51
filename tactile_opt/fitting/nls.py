r"""Geometric least-squares fitting of one primitive: :func:`fit`.

The fit minimises the weighted sum of squared orthogonal distances

.. math:: \min_θ \; \sum_i w_i\, d(p_i; θ)^2

over the minimal parameters θ of the kind (:mod:`tactile_opt.kinds`), with a cached CasADi
solver (:mod:`~tactile_opt.fitting.solvers`) started from a previous fit or from the kind's
automatic starts: when a kind proposes more starts than it refines, all of them are first
screened together (:mod:`~tactile_opt.fitting.screening`) and the best
:attr:`~tactile_opt.kinds.PrimitiveKind.refined` go to the solver. When σ is given and their
optimum fails the χ² test, the next :attr:`~tactile_opt.kinds.PrimitiveKind.widened` ranked
starts take more screening steps and the best of them are solved too (a torus's shortlist
can hold one wrong basin several times). What ``converged`` means is in
:mod:`~tactile_opt.fitting.convergence`.
"""

from __future__ import annotations

import dataclasses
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
    TactileOptError,
    TooFewPointsError,
)
from tactile_opt.fitting.convergence import GRADIENT_TOL, chi2_bound, relative_offset
from tactile_opt.fitting.initialisation import FitContext
from tactile_opt.fitting.parameterisations import kind_spec, minimal_from_primitive
from tactile_opt.fitting.reduction import (
    REDUCE_ABOVE,
    SUBSAMPLE,
    refine_on_all,
    stratified_subsample,
)
from tactile_opt.fitting.result import FitResult
from tactile_opt.fitting.screening import ScreenedStart, screen
from tactile_opt.fitting.solvers import CompiledFit, SolveOutput, bucket_size, compiled_fit
from tactile_opt.geometry import Primitive
from tactile_opt.kinds import LocalFrame, PrimitiveKind, Start, local_frame

__all__ = ["DEGENERACY_RTOL", "PreparedPoints", "fit", "minimal_covariance", "prepare_points"]

_log = logging.getLogger(__name__)

#: Relative singular-value threshold of the degeneracy checks (see :func:`prepare_points`).
DEGENERACY_RTOL = 1e-9
#: Rounding allowance of the degeneracy checks, in units of ``eps · max |x|``.
ROUNDING_FACTOR = 1e3


@dataclass(frozen=True, eq=False)
class PreparedPoints:
    """Validated points of one fit, in world and local coordinates."""

    points: FloatArray  # (N, 3) [m]
    weights: FloatArray  # (N,)
    frame: LocalFrame
    local: FloatArray  # (N, 3) local units


def _weights(weights: ArrayLike | None, n: int) -> FloatArray:
    return as_weights(weights, n)


def spread(points: FloatArray, weights: FloatArray) -> tuple[FloatArray, float]:
    """RMS spreads along the principal directions (3,), descending [m], and the rounding
    floor ``ROUNDING_FACTOR · eps · max |x|`` below which a spread is rounding noise [m].

    The spreads are the singular values of the weighted, centred points (never the square
    roots of covariance eigenvalues: those turn rounding noise of ~1e-16 into ~1e-8)."""
    w = weights / np.sum(weights)
    centred = (points - w @ points) * np.sqrt(w)[:, None]
    sv = np.linalg.svd(centred, compute_uv=False)
    sv = np.concatenate([sv, np.zeros(3 - sv.size)])
    return sv, float(ROUNDING_FACTOR * np.finfo(float).eps * np.max(np.abs(points)))


def _check_degenerate(kind: PrimitiveKind, points: FloatArray, weights: FloatArray) -> None:
    s, floor = spread(points, weights)
    if s[0] <= floor:
        raise DegenerateError(f"points are coincident; a {kind.name} is undetermined")
    if s[1] <= DEGENERACY_RTOL * s[0] + floor:
        raise DegenerateError(f"points are collinear; a {kind.name} is undetermined")
    if kind.min_rank > 2 and s[2] <= DEGENERACY_RTOL * s[0] + floor:
        raise DegenerateError(
            f"points are coplanar; a {kind.name} is undetermined (fit a plane instead)"
        )


def prepare_points(
    points: ArrayLike, kind: str, weights: ArrayLike | None = None
) -> PreparedPoints:
    """Validate the input of a ``kind`` fit and build its local frame.

    The degeneracy checks do not depend on orientation, position or scale: with ``s1 >= s2
    >= s3`` the RMS spreads of the (positively weighted) points along their principal
    directions (:func:`spread`), a set is *coincident* if ``s1 <= f``, *collinear* if
    ``s2 <= 1e-9 s1 + f`` and *coplanar* if ``s3 <= 1e-9 s1 + f``, where
    ``f = 1e3 · eps · max|x|`` covers the rounding of the coordinates themselves (and of the
    SVD, whose error is ``O(√N eps s1)``). Rounding leaves ratios ``s_k / s1`` near 1e-16 (up
    to ``f / s1`` for points far from the origin), while a real touch set has ``s3 / s1`` of
    the noise over the patch size (1e-2 for 1 mm on 10 cm): 1e-9 sits far from both.

    Raises
    ------
    UnknownNameError
        Unknown kind.
    InvalidInputError
        Wrong shape, non-finite values, mismatched or negative weights.
    TooFewPointsError
        Fewer (positively weighted) points than the kind's degrees of freedom.
    DegenerateError
        Coincident or collinear points (any kind), coplanar points (any kind whose
        ``min_rank`` is 3: all but a plane).
    """
    spec = kind_spec(kind)
    pts = as_points(points)
    w = _weights(weights, pts.shape[0])
    live = int(np.count_nonzero(w > 0))
    if live < spec.dof:
        raise TooFewPointsError(
            f"a {kind} fit needs at least {spec.dof} points with positive weight, got {live}"
        )
    _check_degenerate(spec, pts[w > 0], w[w > 0])
    frame = local_frame(pts, w)
    return PreparedPoints(pts, w, frame, frame.to_local(pts))


@dataclass(frozen=True)
class _Candidate:
    out: SolveOutput
    r0: FloatArray
    primitive: Primitive | None
    note: str


def _solve_starts(cf: CompiledFit, prep: PreparedPoints, starts: list[Start]) -> list[_Candidate]:
    spec = kind_spec(cf.kind)
    cands = []
    for theta0, r0 in starts:
        p = cf.pack(prep.local, prep.weights, r0, cf.bucket)
        out = cf.solve(theta0, p)
        prim, note = None, ""
        if np.isfinite(out.cost):
            try:
                prim = spec.from_minimal(out.theta, spec.rotation(out.theta, r0), prep.frame)
            except InvalidInputError as exc:  # e.g. a torus with r >= R
                note = f"invalid {cf.kind}: {exc}"
        cands.append(_Candidate(out, r0, prim, note))
    return cands


def _best(cands: list[_Candidate]) -> _Candidate | None:
    """The valid candidate of lowest cost (the least-squares optimum found); among equal
    costs (within 1e-9 relative), a converged solve."""
    valid = [c for c in cands if c.primitive is not None]
    if not valid:
        return None
    low = min(c.out.cost for c in valid)
    close = [c for c in valid if c.out.cost <= low * (1.0 + 1e-9) + 1e-300]
    return min(close, key=lambda c: (not c.out.success, c.out.cost))


def _polished(cf: CompiledFit, prep: PreparedPoints, best: _Candidate) -> _Candidate:
    """``best`` solved once more from where it stopped if the solver did not succeed (a
    slowly converging start hits the iteration cap), and if that does not succeed either, by
    Ipopt with the exact Hessian (Gauss–Newton crawls along the flat valley of a short, sparse
    cylinder patch whose axis the points barely fix: 12 points, 100 iterations); each kept
    only if no worse."""
    for solver in (cf, compiled_fit(cf.kind, cf.bucket, "ipopt")):
        if best.out.success:
            return best
        again = _solve_starts(solver, prep, [(best.out.theta, best.r0)])[0]
        if again.primitive is not None and again.out.cost <= best.out.cost * (1.0 + 1e-12):
            best = again
    return best


def _valid(spec: PrimitiveKind, theta: FloatArray, r0: FloatArray, frame: LocalFrame) -> bool:
    try:
        spec.from_minimal(theta, spec.rotation(theta, r0), frame)
    except (InvalidInputError, FloatingPointError):
        return False
    return True


def _valid_first(
    spec: PrimitiveKind, ranked: list[ScreenedStart], count: int, frame: LocalFrame
) -> list[Start]:
    """The first ``count`` of ``ranked`` (cheapest first), those giving valid primitives
    first."""
    valid, invalid = [], []
    for s in ranked:
        if len(valid) >= count:
            break
        (valid if _valid(spec, s.theta, s.r0, frame) else invalid).append(s)
    return [(s.theta, s.r0) for s in (valid + invalid)[:count]]


def _shortlist(
    spec: PrimitiveKind, cf: CompiledFit, prep: PreparedPoints, starts: list[Start]
) -> tuple[list[Start], list[Start]]:
    """The kind's ``refined`` most promising starts, valid primitives first, and the next
    ``widened`` in the same order (the reserve :func:`_widened` may use): the ``screened``
    cheapest by initial cost take ``screen_iterations`` batched Gauss–Newton steps and are
    ranked again by cost."""
    if len(starts) <= spec.refined:
        return starts, []
    ranked = screen(cf, prep.local, prep.weights, starts, 0)
    if spec.screen_iterations > 0:
        best = [(s.theta, s.r0) for s in ranked[: spec.screened]]
        ranked = screen(cf, prep.local, prep.weights, best, spec.screen_iterations)
    keep = _valid_first(spec, ranked, spec.refined + spec.widened, prep.frame)
    return keep[: spec.refined], keep[spec.refined :]


def _prefit(kind: str, prep: PreparedPoints, method: str) -> Primitive | None:
    """The automatic fit of ``kind`` to prepared points (for another kind's starts)."""
    try:
        cf = _compiled(kind, prep, method)
        best = _best(_solve_starts(cf, prep, _auto_starts(kind, prep, method)[0]))
    except TactileOptError:
        return None
    return None if best is None else best.primitive


def _auto_starts(
    kind: str, prep: PreparedPoints, method: str
) -> tuple[list[Start], list[Start]]:
    """The shortlist of automatic starts and its reserve (:func:`_shortlist`)."""
    spec = kind_spec(kind)
    ctx = FitContext(prep.local, prep.weights, prep.frame, lambda k: _prefit(k, prep, method))
    starts = spec.starts(ctx)
    if not starts:
        raise ConvergenceError(f"{kind} initialisation produced no start")
    return _shortlist(spec, _compiled(kind, prep, method), prep, starts)


def _compiled(kind: str, prep: PreparedPoints, method: str) -> CompiledFit:
    return compiled_fit(kind, bucket_size(prep.local.shape[0]), method)


def _initial_start(kind: str, initial: FitResult | Primitive, frame: LocalFrame) -> Start:
    prim = initial.primitive if isinstance(initial, FitResult) else initial
    if not isinstance(prim, Primitive):
        raise InvalidInputError(
            f"initial must be a FitResult or a Primitive, got {type(initial).__name__}"
        )
    return minimal_from_primitive(prim, frame, kind)


def _candidates(
    cf: CompiledFit,
    prep: PreparedPoints,
    initial: FitResult | Primitive | None,
    method: str,
    notes: list[str],
) -> tuple[list[_Candidate], list[Start]]:
    """Solves from the warm start (and, if it fails, from the automatic starts too, noted in
    ``notes``) or from the automatic starts; and the automatic starts held in reserve."""
    if initial is None:
        short, reserve = _auto_starts(cf.kind, prep, method)
        return _solve_starts(cf, prep, short), reserve
    cands = _solve_starts(cf, prep, [_initial_start(cf.kind, initial, prep.frame)])
    if not cands[0].out.success or cands[0].primitive is None:
        notes.append("warm start failed; re-initialised")
        short, reserve = _auto_starts(cf.kind, prep, method)
        return cands + _solve_starts(cf, prep, short), reserve
    return cands, []


def _chi2_passes(cost: float, weights: FloatArray, dof: int, ref: float) -> bool:
    """The χ² test of ``converged``: ``cost / ref² <= chi2_bound(N - dof)`` (local units, ``N``
    the points of positive weight)."""
    live = int(np.count_nonzero(weights > 0))
    return bool(cost / ref**2 <= chi2_bound(live - dof))


def _consistent(cf: CompiledFit, prep: PreparedPoints, cand: _Candidate, sigma: float) -> bool:
    """Whether a candidate's cost passes the χ² test of :func:`_verdict` at ``sigma``."""
    dof = kind_spec(cf.kind).dof
    return _chi2_passes(cand.out.cost, prep.weights, dof, sigma / prep.frame.scale)


def _widened(
    cf: CompiledFit,
    prep: PreparedPoints,
    cands: list[_Candidate],
    reserve: list[Start],
    sigma: float | None,
    notes: list[str],
) -> list[_Candidate]:
    """``cands``, and when their optimum fails the χ² test at a given ``sigma``, the best
    ``refined`` of the reserve after twice the screening's batched Gauss–Newton steps more.

    A ring torus's shortlist can hold one wrong basin four times: on a 12-touch patch (a CI
    random example) the optimum's starts ranked 20th and 35th of 134 after the screening, and
    first after ten more steps."""
    best = _best(cands)
    if sigma is None or not reserve or (best is not None and _consistent(cf, prep, best, sigma)):
        return cands
    spec = kind_spec(cf.kind)
    ranked = screen(cf, prep.local, prep.weights, reserve, 2 * spec.screen_iterations)
    more = _solve_starts(cf, prep, _valid_first(spec, ranked, spec.refined, prep.frame))
    notes.append(f"χ² test failed on the shortlist: {len(more)} more of {len(reserve)} solved")
    return cands + more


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
    kind : str
        A registered kind (:data:`tactile_opt.kinds.KINDS`): "plane", "sphere",
        "cylinder", "cone", "torus", "elliptic_cylinder".
    sigma : float, optional
        Noise standard deviation of a unit-weight point [m]; estimated from the residuals if
        omitted, as ``√(Σ w r² / (N − dof))`` (so then at least ``dof + 1`` points are
        needed). Scales the covariance and enables the χ² test of ``converged``.
    weights : (N,) array_like, optional
        Non-negative weights (relative inverse variances; zero drops a point).
    initial : FitResult or Primitive, optional
        Warm start (same kind, or one in the kind's ``warm_from``: a cylinder may start a
        cone). If its solve fails, the automatic initialisation is tried too (noted in
        ``status``).
    strict : bool
        Raise :class:`~tactile_opt.errors.ConvergenceError` instead of returning an
        unconverged result.
    method : {"gauss-newton", "ipopt"}
        Solver (see :mod:`~tactile_opt.fitting.solvers`).

    Above :data:`~tactile_opt.fitting.reduction.REDUCE_ABOVE` points the fit is first made on
    a stratified subsample and then refined on all points (:mod:`~tactile_opt.fitting.reduction`:
    linear in N); the residuals, σ, the checks and the covariance are of all points.

    Returns
    -------
    FitResult
        ``converged`` is the verdict of :mod:`~tactile_opt.fitting.convergence`;
        ``solver_success`` the solver's own.

    Raises
    ------
    UnknownNameError, InvalidInputError, TooFewPointsError, DegenerateError
        Bad input (see :func:`prepare_points`); also TooFewPointsError when ``sigma`` is
        omitted and there are only ``dof`` points (the fit interpolates them: zero residual
        degrees of freedom leave σ undefined, never a NaN).
    ConvergenceError
        ``strict`` and the fit did not converge, or no start produced a valid primitive.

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
    else:
        _check_estimable(kind, prep.weights)
    strict = as_flag(strict, "strict")
    work = _reduced(prep)
    cf = _compiled(kind, work, method)
    notes: list[str] = []
    cands, reserve = _candidates(cf, work, initial, method, notes)
    cands = _widened(cf, work, cands, reserve, sigma, notes)
    best = _best(cands)
    if best is not None:
        best = _polished(cf, work, best)
    if best is not None and work is not prep:
        best = _refined(cf, prep, best, notes)
    if best is None:
        reasons = "; ".join(sorted({c.note for c in cands if c.note})) or "non-finite cost"
        raise ConvergenceError(
            f"{kind} fit found no valid {kind} from {len(cands)} starts: {reasons}"
        )
    result = _make_result(cf, prep, best, sigma, notes, len(cands), t_start)
    if strict and not result.converged:
        raise ConvergenceError(f"{kind} fit did not converge: {result.status}")
    if not result.converged:
        _log.debug("%s fit did not converge: %s", kind, result.status)
    return result


def _check_estimable(kind: str, weights: FloatArray) -> None:
    """σ is estimated from ``N − dof`` residual degrees of freedom: none is a typed error."""
    dof = kind_spec(kind).dof
    live = int(np.count_nonzero(weights > 0))
    if live <= dof:
        raise TooFewPointsError(
            f"a {kind} fit of {live} points interpolates them (the kind has {dof} degrees of "
            f"freedom): the noise σ cannot be estimated from zero residual degrees of freedom; "
            f"give sigma= or at least {dof + 1} points"
        )


def _reduced(prep: PreparedPoints) -> PreparedPoints:
    """``prep`` itself, or above :data:`~tactile_opt.fitting.reduction.REDUCE_ABOVE` points its
    stratified subsample in the same frame (:mod:`~tactile_opt.fitting.reduction`)."""
    if int(np.count_nonzero(prep.weights > 0)) <= REDUCE_ABOVE:
        return prep
    idx = stratified_subsample(prep.local, prep.weights, SUBSAMPLE)
    return PreparedPoints(prep.points[idx], prep.weights[idx], prep.frame, prep.local[idx])


def _refined(
    cf: CompiledFit, prep: PreparedPoints, best: _Candidate, notes: list[str]
) -> _Candidate:
    """``best`` (a subsample's optimum) refined on all points of ``prep``."""
    out, note = refine_on_all(cf, prep.local, prep.weights, best.out, best.r0)
    spec = kind_spec(cf.kind)
    try:
        prim = spec.from_minimal(out.theta, spec.rotation(out.theta, best.r0), prep.frame)
    except InvalidInputError as exc:  # keep the subsample's optimum, as not converged
        notes.append(f"refinement on all points left the {cf.kind}s ({exc}): subsample fit")
        return dataclasses.replace(best, out=dataclasses.replace(best.out, success=False))
    notes.append(f"fitted on a stratified subsample of {SUBSAMPLE} points, {note}")
    return _Candidate(out, best.r0, prim, "")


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


def _verdict(
    spec: PrimitiveKind,
    jac: FloatArray,
    res_local: FloatArray,
    weights: FloatArray,
    sigma: float | None,
    scale: float,
) -> tuple[float, bool | None, list[str]]:
    """Relative offset, χ² consistency (None without a given σ) and notes of a solution."""
    cost = float(weights @ (res_local * res_local))
    live = int(np.count_nonzero(weights > 0))
    notes: list[str] = []
    if sigma is None:
        ref = np.sqrt(cost / (live - spec.dof)) if live > spec.dof else 0.0
        consistent = None
    else:
        ref = sigma / scale
        consistent = _chi2_passes(cost, weights, spec.dof, ref)
        if not consistent:
            rms = np.sqrt(cost / np.sum(weights)) / ref
            notes.append(f"χ² test failed: RMS {rms:.3g} σ (not consistent with the noise)")
    offset = relative_offset(jac, weights, res_local, float(ref))
    if not offset <= GRADIENT_TOL:
        notes.append(f"gradient not small: relative offset {offset:.3g} > {GRADIENT_TOL:g}")
    return offset, consistent, notes


def _make_result(
    cf: CompiledFit,
    prep: PreparedPoints,
    best: _Candidate,
    sigma: float | None,
    notes: list[str],
    n_starts: int,
    t_start: float,
) -> FitResult:
    spec = kind_spec(cf.kind)
    theta, r0 = spec.recentred(best.out.theta, best.r0)
    scale = prep.frame.scale
    w = prep.weights
    res_local, jac = cf.values_all(theta, prep.local, w, r0)
    res = res_local * scale
    cost = float(w @ (res * res))
    live = int(np.count_nonzero(w > 0))
    offset, consistent, checks = _verdict(spec, jac, res_local, w, sigma, scale)
    estimated = sigma is None
    if sigma is None:
        sigma = float(np.sqrt(cost / (live - spec.dof))) if live > spec.dof else float("nan")
    cov, ok = minimal_covariance(jac, w, sigma / scale)
    if not ok:
        notes.append("singular information matrix (covariance is inf)")
    notes += spec.notes(theta) + checks
    return FitResult(
        kind=cf.kind,
        primitive=best.primitive,  # type: ignore[arg-type]
        residuals=res,
        rms=float(np.sqrt(cost / np.sum(w))),
        cost=cost,
        sigma=sigma,
        sigma_estimated=estimated,
        minimal_params=theta,
        minimal_covariance=cov,
        converged=bool(best.out.success and ok and not checks),
        status="; ".join([best.out.status, *notes]),
        iterations=best.out.iterations,
        solve_time=time.perf_counter() - t_start,
        n_starts=n_starts,
        frame=prep.frame,
        reference=r0,
        solver_success=best.out.success,
        relative_offset=offset,
        consistent=consistent,
    )
