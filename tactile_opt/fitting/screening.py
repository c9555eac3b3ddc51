r"""Screening many automatic starts at once: a batched Levenberg–Marquardt.

A kind's initialisers may propose a hundred starts (e.g. every searched axis direction of a
torus). Solving each with the full solver would cost a hundred solves; instead all starts take
a few damped Gauss–Newton steps *together*,

.. math:: (J_s^T W J_s + λ_s \operatorname{diag}(J_s^T W J_s))\,δ_s = −J_s^T W r_s,

with one vectorised evaluation of the kind's CasADi residual and Jacobian per step (CasADi maps
the compiled function over the columns), a step accepted only where it lowers the start's
cost (``λ_s`` divided by 3, else multiplied by 4). The starts are then ranked by their cost
and the best few go to the full solver: a start that only *becomes* good after a few steps is
not lost, as it would be by ranking initial costs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.fitting.solvers import CompiledFit
from tactile_opt.kinds import Start

__all__ = ["INITIAL_DAMPING", "ScreenedStart", "screen"]

#: Initial Levenberg–Marquardt damping (relative to the diagonal of JᵀWJ).
INITIAL_DAMPING = 1e-3


@dataclass(frozen=True)
class ScreenedStart:
    """One start after screening (local units)."""

    cost: float  # Σ w d² after the screening steps (inf if not finite)
    theta: FloatArray  # (dof,)
    r0: FloatArray  # (3, 3)


def _evaluate(
    cf: CompiledFit, theta: FloatArray, p: FloatArray, n: int, jacobian: bool
) -> tuple[FloatArray, FloatArray | None]:
    """Residuals (S, n) and Jacobians (S, n, dof) of S starts (columns of ``theta``)."""
    s, dof = theta.shape[1], theta.shape[0]
    if not jacobian:
        r = np.asarray(cf.residual(theta, p), dtype=float).reshape(cf.bucket, s)
        return r[:n].T, None
    r_dm, j_dm = cf.residual_jacobian(theta, p)
    r = np.asarray(r_dm, dtype=float).reshape(cf.bucket, s)[:n].T
    j = np.asarray(j_dm, dtype=float).reshape(cf.bucket, s, dof)[:n].transpose(1, 0, 2)
    return r, j


def _solve_steps(lhs: FloatArray, grad: FloatArray) -> FloatArray:
    """``−lhs⁻¹ grad`` for every start (S, dof); a singular system gives a zero step."""
    with np.errstate(invalid="ignore", over="ignore"):
        try:
            return -np.linalg.solve(lhs, grad[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            out = np.zeros_like(grad)
            for i in range(grad.shape[0]):
                out[i] = -np.linalg.lstsq(lhs[i], grad[i], rcond=None)[0]
            return out


def screen(
    cf: CompiledFit,
    local: FloatArray,
    weights: FloatArray,
    starts: list[Start],
    iterations: int,
) -> list[ScreenedStart]:
    """Every start after ``iterations`` batched LM steps (0: as given), cheapest first.

    Parameters
    ----------
    cf : CompiledFit
        The compiled kind (its bucket holds the points).
    local : (N, 3) ndarray
        Local points.
    weights : (N,) ndarray
        Their weights.
    starts : list of (theta, r0)
        Starts of the kind.
    iterations : int
        Damped Gauss–Newton steps.
    """
    n = local.shape[0]
    theta = np.column_stack([np.asarray(t, dtype=float) for t, _ in starts])
    p = np.column_stack([cf.pack(local, weights, r0, cf.bucket) for _, r0 in starts])
    dof = theta.shape[0]
    r, _ = _evaluate(cf, theta, p, n, jacobian=False)
    with np.errstate(invalid="ignore", over="ignore"):
        cost = np.where(np.all(np.isfinite(r), axis=1), (r * r) @ weights, np.inf)
    damping = np.full(theta.shape[1], INITIAL_DAMPING)
    eye = np.eye(dof)
    for _ in range(iterations):
        live = np.isfinite(cost)
        if not np.any(live):
            break
        _, jac = _evaluate(cf, theta, p, n, jacobian=True)
        assert jac is not None
        jac = np.where(np.isfinite(jac), jac, 0.0)
        rr = np.where(np.isfinite(r), r, 0.0)
        info = np.einsum("sbi,b,sbj->sij", jac, weights, jac)
        grad = np.einsum("sbi,b,sb->si", jac, weights, rr)
        diag = np.einsum("sii->si", info)
        lhs = info + (damping[:, None] * (diag + 1e-12))[:, :, None] * eye
        step = _solve_steps(lhs, grad)
        step = np.where(np.isfinite(step), step, 0.0)
        trial = theta + step.T
        r_t, _ = _evaluate(cf, trial, p, n, jacobian=False)
        with np.errstate(invalid="ignore", over="ignore"):
            c_t = np.where(np.all(np.isfinite(r_t), axis=1), (r_t * r_t) @ weights, np.inf)
        better = c_t < cost
        theta = np.where(better, trial, theta)
        r = np.where(better[:, None], r_t, r)
        cost = np.where(better, c_t, cost)
        damping = np.where(better, damping / 3.0, damping * 4.0)
    order = np.argsort(cost, kind="stable")
    return [ScreenedStart(float(cost[i]), theta[:, i].copy(), starts[i][1]) for i in order]
