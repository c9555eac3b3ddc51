r"""Screening many automatic starts at once: a batched Levenberg–Marquardt.

A kind's initialisers may propose a hundred starts (e.g. every searched axis direction of a
torus). Solving each with the full solver would cost a hundred solves; instead all starts take
a few damped Gauss–Newton steps *together*,

.. math:: (J_s^T W J_s + λ_s \operatorname{diag}(J_s^T W J_s))\,δ_s = −J_s^T W r_s,

with one evaluation of the kind's compiled normal equations per step, mapped by CasADi over
the columns (the starts), and a step accepted only where it lowers the start's cost (``λ_s``
divided by 3, else multiplied by 4). The starts are then ranked by their cost and the best few
go to the full solver: a start that only *becomes* good after a few steps is not lost, as it
would be by ranking initial costs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.fitting._casadi import casadi_module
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


def _finite_cost(values: Any) -> FloatArray:
    c = np.asarray(values, dtype=float).ravel()
    return np.where(np.isfinite(c), c, np.inf)


def _solve_steps(lhs: FloatArray, grad: FloatArray) -> FloatArray:
    """``−lhs⁻¹ grad`` for every start (S, dof); a singular system gives a least-squares step."""
    with np.errstate(invalid="ignore", over="ignore"):
        try:
            return -np.linalg.solve(lhs, grad[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            out = np.zeros_like(grad)
            for i in range(grad.shape[0]):
                out[i] = -np.linalg.lstsq(lhs[i], grad[i], rcond=None)[0]
            return out


def _packed(cf: CompiledFit, local: FloatArray, weights: FloatArray, starts: list[Start]) -> Any:
    """The solver parameters of every start (columns), as one CasADi matrix: the points and
    weights are shared, only the reference rotation differs."""
    base = cf.pack(local, weights, np.eye(3), cf.bucket)
    p = np.repeat(base[:, None], len(starts), axis=1)
    p[-9:] = np.column_stack([np.asarray(r0, dtype=float).ravel(order="F") for _, r0 in starts])
    return casadi_module().DM(p)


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
    theta = np.column_stack([np.asarray(t, dtype=float) for t, _ in starts])
    p = _packed(cf, local, weights, starts)
    dof, count = theta.shape
    cost = _finite_cost(cf.cost(theta, p))
    damping = np.full(count, INITIAL_DAMPING)
    eye = np.eye(dof)
    for _ in range(iterations):
        if not np.any(np.isfinite(cost)):
            break
        _, info_dm, grad_dm = cf.normal_equations(theta, p)
        info = np.asarray(info_dm, dtype=float).reshape(dof, count, dof).transpose(1, 0, 2)
        grad = np.asarray(grad_dm, dtype=float).T
        bad = ~(np.all(np.isfinite(info), axis=(1, 2)) & np.all(np.isfinite(grad), axis=1))
        info[bad], grad[bad] = eye, 0.0
        diag = np.einsum("sii->si", info)
        lhs = info + (damping[:, None] * (diag + 1e-12))[:, :, None] * eye
        step = _solve_steps(lhs, grad)
        trial = theta + np.where(np.isfinite(step), step, 0.0).T
        c_t = _finite_cost(cf.cost(trial, p))
        better = c_t < cost
        theta = np.where(better, trial, theta)
        cost = np.where(better, c_t, cost)
        damping = np.where(better, damping / 3.0, damping * 4.0)
    order = np.argsort(cost, kind="stable")
    return [ScreenedStart(float(cost[i]), theta[:, i].copy(), starts[i][1]) for i in order]
