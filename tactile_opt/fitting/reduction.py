r"""Large point sets: fit a stratified subsample, then refine on every point.

A fit's cost grows with the padded bucket of its solver (:mod:`~tactile_opt.fitting.solvers`):
the automatic starts, the screening and every solver iteration evaluate all points. Above
:data:`REDUCE_ABOVE` positively weighted points, :func:`~tactile_opt.fitting.fit` therefore

1. picks a spatially stratified subsample of :data:`SUBSAMPLE` points
   (:func:`stratified_subsample`: deterministic, no random draw) and runs the usual fit on it,
   in the frame of the whole set, with the solver of the subsample's bucket;
2. refines that optimum on *all* N points by Levenberg–Marquardt steps
   (:func:`refine_on_all`),

   .. math:: (J^T W J + λ\,\operatorname{diag} J^T W J)\,δ = −J^T W r,

   with the residuals and Jacobian of all points evaluated by
   :meth:`~tactile_opt.fitting.solvers.CompiledFit.values_all` (a vectorised replay of the
   kind's single-point expression): time and memory linear in N, no solver built for N.
   Near the optimum the steps converge quadratically for small residuals, so a few passes
   over the points suffice.

The residuals, the χ² test, the relative offset and the covariance ``σ² (JᵀWJ)⁻¹`` of the
result are computed on all N points, as for a small set. ``benchmarks/bench_scaling.py``
measures the scaling.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.fitting.solvers import CompiledFit, SolveOutput

__all__ = [
    "REDUCE_ABOVE",
    "SUBSAMPLE",
    "normal_equations",
    "refine_on_all",
    "stratified_subsample",
]

#: Point sets with more positively weighted points than this are reduced first.
REDUCE_ABOVE = 2048
#: Size of the stratified subsample (a solver bucket, 8·2⁶: its solves cost half those of 1024
#: points, and its optimum is close enough for the refinement on all points to converge in a
#: few steps).
SUBSAMPLE = 512
#: Largest number of refinement steps on all points.
MAX_REFINE = 30
#: A refinement step smaller than this (relative to ``1 + |θ|``) ends the refinement.
STEP_TOL = 1e-10
#: An undamped Gauss–Newton step this small (relative) is the last one, taken without another
#: pass over the points: the convergence is quadratic there, and the result's relative offset
#: (computed on all points, :mod:`~tactile_opt.fitting.convergence`) checks the end point.
FINAL_STEP = 1e-6


def stratified_subsample(local: FloatArray, weights: FloatArray, size: int) -> np.ndarray:
    """Indices of ``size`` positively weighted points spread over the set like the set.

    The bounding box of the points (local units) is cut into about ``size`` cells, the points
    are ordered cell by cell, and ``size`` evenly spaced positions of that order are taken:
    each cell contributes in proportion to its points (proportional stratified sampling), and
    the choice is deterministic (the same points always give the same subsample).

    Parameters
    ----------
    local : (N, 3) ndarray
        Points in local units.
    weights : (N,) ndarray
        Their weights; only points of positive weight are chosen.
    size : int
        Subsample size.

    Returns
    -------
    (min(size, M),) ndarray of int
        Sorted indices into ``local`` (M the number of positively weighted points).
    """
    live = np.flatnonzero(weights > 0)
    if live.size <= size:
        return live
    per_axis = max(1, math.ceil(size ** (1.0 / 3.0)))
    key = np.zeros(live.size, dtype=np.int64)
    for axis in range(3):  # one contiguous coordinate at a time (strided reductions are slow)
        q = np.ascontiguousarray(local[live, axis])
        lo, span = float(q.min()), float(q.max() - q.min())
        cell = ((q - lo) * (per_axis / span)).astype(np.int64) if span > 0 else np.zeros_like(key)
        key = key * per_axis + np.minimum(cell, per_axis - 1)
    dtype = np.int16 if per_axis**3 < 2**15 else np.int64  # 16 bits: a linear radix sort
    order = np.argsort(key.astype(dtype), kind="stable")  # cell by cell, input order inside
    picks = ((np.arange(size) + 0.5) * (live.size / size)).astype(np.int64)
    return np.sort(live[order[picks]])


def normal_equations(
    cf: CompiledFit, theta: FloatArray, local: FloatArray, weights: FloatArray, r0: FloatArray
) -> tuple[float, FloatArray, FloatArray]:
    """``(Σ w d², JᵀWJ (dof, dof), JᵀWd (dof,))`` over all points (local units)."""
    d, jac = cf.values_all(theta, local, weights, r0)
    wd = weights * d
    with np.errstate(all="ignore"):
        return float(wd @ d), jac.T @ (jac * weights[:, None]), jac.T @ wd


def refine_on_all(
    cf: CompiledFit,
    local: FloatArray,
    weights: FloatArray,
    start: SolveOutput,
    r0: FloatArray,
) -> tuple[SolveOutput, str]:
    """Levenberg–Marquardt refinement of ``start`` on all points, and a note for the status.

    A step is kept only where it lowers the cost (damping divided by 3, else multiplied by
    4); the refinement ends when the next step is below :data:`STEP_TOL` relative to
    ``1 + |θ|`` (or, undamped, below :data:`FINAL_STEP`: then it is taken unchecked), when no
    damping lowers the cost (the start is a minimum to rounding), or after
    :data:`MAX_REFINE` steps. ``success`` is the subsample solve's and the
    refinement's (a step that ended small or a minimum to rounding).
    """
    theta = np.asarray(start.theta, dtype=float)
    cost, info, grad = normal_equations(cf, theta, local, weights, r0)
    if not (math.isfinite(cost) and np.all(np.isfinite(info)) and np.all(np.isfinite(grad))):
        return dataclasses.replace(start, success=False), "refinement on all points failed"
    damping, steps, done = 0.0, 0, False
    while steps < MAX_REFINE and not done:
        diag = np.diag(info) + 1e-12 * max(float(np.max(np.diag(info))), 1e-300)
        try:
            step = -np.linalg.solve(info + damping * np.diag(diag), grad)
        except np.linalg.LinAlgError:
            step = -np.linalg.lstsq(info, grad, rcond=None)[0]
        size = float(np.max(np.abs(step))) / (1.0 + float(np.max(np.abs(theta))))
        if size <= STEP_TOL:
            done = True  # the remaining step is rounding: a minimum
            break
        if size <= FINAL_STEP and damping == 0.0:
            theta, done = theta + step, True  # checked by the result's offset on all points
            break
        trial = theta + step
        c_t, i_t, g_t = normal_equations(cf, trial, local, weights, r0)
        steps += 1
        if math.isfinite(c_t) and c_t <= cost:
            theta, cost, info, grad = trial, c_t, i_t, g_t
            damping /= 3.0
        else:
            damping = 1e-6 if damping == 0.0 else damping * 4.0
            done = damping > 1e6  # no damped step lowers the cost: a minimum to rounding
    out = SolveOutput(theta, cost, start.success and done, start.status, start.iterations + steps)
    return out, f"refined on all {local.shape[0]} points ({steps} Gauss–Newton steps)"
