"""The convex Best Cone program as a DPP cvxpy problem, built once per size bucket.

    minimise t   subject to   U N <= t 1,   ||N|| <= 1,   [cos β ||N|| <= a·N]

``U`` (rows ``u_i``) is a ``cp.Parameter`` padded to the bucket size by repeating its first
row (a repeated constraint changes nothing), so a new number of points re-uses the compiled
problem of its bucket. For ``t* < 0`` the optimum has ``||N|| = 1`` and is the exact answer of
the spherical problem; ``t* ≈ 0`` (``N ≈ 0``) means the directions are not in an open hemisphere.

cvxpy is imported here only, and only when a problem is first built.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray

logger = logging.getLogger(__name__)

#: Smallest bucket; buckets double from here (8, 16, 32, ...).
MIN_BUCKET = 8


def bucket_size(m: int) -> int:
    """The padded row count used for ``m`` directions (the next power of two >= 8)."""
    return max(MIN_BUCKET, 1 << max(0, int(m - 1).bit_length()))


@dataclass(frozen=True)
class SocpProblem:
    """A compiled problem and its parameters (``axis``/``cos`` are ``None`` without a cap)."""

    problem: Any
    directions: Any
    normal: Any
    t: Any
    axis: Any
    cos: Any


def build_socp(size: int, with_cap: bool) -> SocpProblem:
    """Build the DPP problem for ``size`` padded directions (callers cache it)."""
    import cvxpy as cp

    u = cp.Parameter((size, 3), name="directions")
    n = cp.Variable(3, name="N")
    t = cp.Variable(name="t")
    constraints = [u @ n <= t, cp.norm(n, 2) <= 1.0]
    axis = cos = None
    if with_cap:
        axis = cp.Parameter(3, name="axis")
        cos = cp.Parameter(nonneg=True, name="cos_half_angle")
        constraints.append(cos * cp.norm(n, 2) <= axis @ n)
    problem = cp.Problem(cp.Minimize(t), constraints)
    assert problem.is_dpp(), "the Best Cone SOCP must be DPP to be compiled once"
    logger.debug("built Best Cone SOCP for %d directions (cap=%s)", size, with_cap)
    return SocpProblem(problem, u, n, t, axis, cos)


def solve_socp(
    prob: SocpProblem, u: FloatArray, cap_axis: FloatArray | None, cap_cos: float | None
) -> tuple[FloatArray, float] | None:
    """Solve the built ``prob`` for unit directions ``u`` (M, 3) (``M <= size``), optionally
    with a convex cap (``cap_cos >= 0``; ``prob`` must have been built ``with_cap``).

    Returns
    -------
    (N, t) or None
        The optimal ``N`` (3,) (not normalised) and ``t*``; ``None`` if Clarabel reports a
        status other than optimal.
    """
    import cvxpy as cp

    m = len(u)
    size = prob.directions.shape[0]
    padded = np.empty((size, 3))
    padded[:m] = u
    padded[m:] = u[0]
    prob.directions.value = padded
    if cap_axis is not None:
        prob.axis.value = np.asarray(cap_axis, dtype=float)
        prob.cos.value = float(cap_cos)
    try:
        prob.problem.solve(solver=cp.CLARABEL, verbose=False)
    except cp.error.SolverError as exc:
        logger.debug("Clarabel failed on the Best Cone SOCP: %s", exc)
        return None
    if prob.problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        logger.debug("Best Cone SOCP status %s", prob.problem.status)
        return None
    return np.array(prob.normal.value, dtype=float), float(prob.t.value)


def solve_socp_clarabel(
    u: FloatArray, cap_axis: FloatArray | None, cap_cos: float | None
) -> tuple[FloatArray, float] | None:
    """The same SOCP through Clarabel's own API (no cvxpy canonicalisation; faster).

    Variables ``x = (N, t)``; Clarabel's form ``A x + s = b, s in K`` with

    * ``s = t - u_i·N >= 0``               (nonnegative cone, M rows),
    * ``s = (1, N)``                       (second-order cone: ``||N|| <= 1``),
    * ``s = (a·N, cos β N)``               (second-order cone: the cap, if given).

    Returns ``(N, t*)`` or ``None`` if Clarabel does not report ``Solved``.
    """
    import clarabel
    from scipy import sparse

    m = len(u)
    blocks = [
        np.hstack([u, -np.ones((m, 1))]),
        np.zeros((1, 4)),
        np.hstack([-np.eye(3), np.zeros((3, 1))]),
    ]
    rhs = [np.zeros(m), np.ones(1), np.zeros(3)]
    cones = [clarabel.NonnegativeConeT(m), clarabel.SecondOrderConeT(4)]
    if cap_axis is not None:
        blocks += [
            np.hstack([-np.asarray(cap_axis)[None, :], np.zeros((1, 1))]),
            np.hstack([-float(cap_cos) * np.eye(3), np.zeros((3, 1))]),
        ]
        rhs.append(np.zeros(4))
        cones.append(clarabel.SecondOrderConeT(4))
    a = sparse.csc_matrix(np.vstack(blocks))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solver = clarabel.DefaultSolver(
        sparse.csc_matrix((4, 4)),
        np.array([0.0, 0.0, 0.0, 1.0]),
        a,
        np.concatenate(rhs),
        cones,
        settings,
    )
    sol = solver.solve()
    if str(sol.status) not in ("Solved", "AlmostSolved"):
        logger.debug("Clarabel status %s on the Best Cone SOCP", sol.status)
        return None
    x = np.array(sol.x, dtype=float)
    return x[:3], float(x[3])
