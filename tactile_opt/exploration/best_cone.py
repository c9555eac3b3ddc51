"""Best Cone: the widest cone with vertex at the end effector that contains no touched point.

With ``u_i = (P_i - P_ee) / |P_i - P_ee|`` the unit directions from the end effector to the
touched points, the Best Cone axis is (Mazzini et al. 2009, Sec. III-C)

    N* = argmax_{|N| = 1, N in C}  min_i angle(N, u_i)
       = argmin_{|N| = 1, N in C}  max_i u_i·N,

and its half-angle is ``arccos(max_i u_i·N*)``. ``C`` is an optional cap of admissible
directions (:class:`AllowedCone`). Two exact methods:

``"socp"``
    When the ``u_i`` lie in an open hemisphere (the cone is wider than a half-space), the
    problem is the convex SOCP ``min t s.t. u_i·N <= t, ||N|| <= 1`` (+ ``cos β ||N|| <= a·N``),
    solved by Clarabel through a DPP cvxpy problem built once per size bucket.
``"global"``
    Always applicable: exact candidates from the convex hull (spherical Delaunay/Voronoi
    structure) of the ``u_i`` — Voronoi vertices, Voronoi-edge minima, cap-boundary points —
    see :mod:`tactile_opt.exploration._spherical`.

``method="auto"`` tries the SOCP and switches to the global method when ``t* > -ε`` (the
directions surround the end effector, or the cap pushes the optimum to ``>= 90°``).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tactile_opt._validation import (
    MIN_NORM,
    FloatArray,
    as_finite,
    as_points,
    as_unit_vector3,
    as_vector3,
    frozen,
)
from tactile_opt.errors import DegenerateError, InvalidInputError, UnknownNameError
from tactile_opt.exploration import _cone_socp
from tactile_opt.exploration._spherical import (
    Cap,
    angles_to,
    distinct_directions,
    polish,
    solve_global,
)

__all__ = ["METHODS", "AllowedCone", "BestConeSolver", "ConeResult", "best_cone"]

logger = logging.getLogger(__name__)

#: Values of :attr:`ConeResult.method`.
METHODS = ("socp", "global", "degenerate")
#: Values of the ``method`` argument of :meth:`BestConeSolver.solve`: ``"socp"`` calls
#: Clarabel directly, ``"socp-cvxpy"`` solves the same program as the reference DPP cvxpy problem.
SOLVE_METHODS = ("auto", "socp", "socp-cvxpy", "global")

#: ``t*`` above ``-HEMISPHERE_MARGIN`` is treated as "not in an open hemisphere": 100 times
#: Clarabel's default gap tolerance (1e-8), so a solver's near-zero ``t*`` is never taken for
#: a convex answer.
HEMISPHERE_MARGIN = 1e-6
#: A point whose angle to the axis is within this of the half-angle bounds the cone [rad]
#: (a few ulps of ``atan2`` at unit scale, with margin for the inputs' rounding).
ACTIVE_TOL = 1e-9
#: Slack [rad] with which a solution is accepted as inside the allowed cone.
CAP_TOL = 1e-9
_DEFAULT_AXIS = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class AllowedCone:
    """Admissible directions: unit ``N`` with ``angle(N, axis) <= half_angle``.

    Parameters
    ----------
    axis : (3,) array_like
        Cone axis (normalised on construction).
    half_angle : float
        Half-angle [rad] in ``(0, π]``; ``π`` admits every direction, ``> π/2`` is a
        non-convex set (the complement of a cone).
    """

    axis: FloatArray  # (3,) unit
    half_angle: float  # [rad], in (0, π]

    def __post_init__(self) -> None:
        object.__setattr__(self, "axis", as_unit_vector3(self.axis, "AllowedCone axis"))
        beta = as_finite(self.half_angle, "AllowedCone half_angle")
        if not 0.0 < beta <= np.pi:
            raise InvalidInputError(f"AllowedCone half_angle must be in (0, pi] rad, got {beta}")
        object.__setattr__(self, "half_angle", beta)

    def contains(self, directions: ArrayLike, tol: float = CAP_TOL) -> NDArray[np.bool_]:
        """Whether each unit direction (M, 3) lies within the cone, up to ``tol`` [rad]."""
        d = np.atleast_2d(np.asarray(directions, dtype=float))
        return angles_to(d, self.axis) <= self.half_angle + tol


@dataclass(frozen=True)
class ConeResult:
    """The Best Cone: its axis ``direction`` and ``half_angle``.

    Attributes
    ----------
    direction : (3,) ndarray
        Unit axis of the widest empty cone (world frame).
    half_angle : float
        ``min_i angle(direction, u_i)`` [rad] in ``[0, π]`` (``π`` with no points).
    method : str
        ``"socp"``, ``"global"`` or ``"degenerate"`` (no points, or at most two distinct
        directions, solved in closed form).
    active : (K,) ndarray of int
        Indices of the points at the half-angle (within ``ACTIVE_TOL``): they bound the cone.
    """

    direction: FloatArray  # (3,) unit
    half_angle: float  # [rad]
    method: str
    active: NDArray[np.intp] = field(default_factory=lambda: np.empty(0, dtype=np.intp))

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction", as_unit_vector3(self.direction, "direction"))
        h = as_finite(self.half_angle, "ConeResult half_angle")
        if not 0.0 <= h <= np.pi:
            raise InvalidInputError(f"ConeResult half_angle must be in [0, pi] rad, got {h}")
        object.__setattr__(self, "half_angle", h)
        if self.method not in METHODS:
            raise UnknownNameError("cone method", self.method, METHODS)
        active = np.array(self.active, dtype=np.intp).reshape(-1)
        active.setflags(write=False)
        object.__setattr__(self, "active", active)


def _unit_directions(origin: ArrayLike, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
    pee = as_vector3(origin, "origin")
    p = as_points(points, "points", allow_empty=True)
    if len(p) == 0:
        return pee, p
    diff = p - pee
    dist = np.linalg.norm(diff, axis=1)
    scale = max(1.0, float(np.abs(pee).max()))
    close = dist <= MIN_NORM * scale
    if np.any(close):
        bad = int(np.argmax(close))
        raise DegenerateError(
            f"points row {bad} coincides with the origin {pee.tolist()} "
            f"(distance {dist[bad]:.3g} m): its direction is undefined"
        )
    return pee, diff / dist[:, None]


def _cap(allowed: AllowedCone | None) -> Cap | None:
    if allowed is None or allowed.half_angle >= np.pi:
        return None
    return Cap(
        np.array(allowed.axis), float(np.cos(allowed.half_angle)), float(np.sin(allowed.half_angle))
    )


class BestConeSolver:
    """A reusable Best Cone solver.

    The reference cvxpy SOCPs (``method="socp-cvxpy"``) are built once per size bucket
    (8, 16, 32, ... padded directions, with or without a cap) and cached on the instance; the
    default path calls Clarabel's own API, whose setup is cheaper than cvxpy's re-solve.

    Examples
    --------
    >>> solver = BestConeSolver()
    >>> res = solver.solve([0, 0, 0], [[1, 0, 0], [0, 1, 0]])
    >>> bool(np.allclose(res.direction, -np.array([1, 1, 0]) / np.sqrt(2)))
    True
    """

    def __init__(self) -> None:
        self._problems: dict[tuple[int, bool], Any] = {}

    @property
    def built(self) -> tuple[tuple[int, bool], ...]:
        """The ``(bucket size, with cap)`` problems compiled so far."""
        return tuple(sorted(self._problems))

    def _socp(
        self, u: FloatArray, cap: Cap | None, use_cvxpy: bool
    ) -> tuple[FloatArray, float] | None:
        convex_cap = cap if cap is not None and cap.cos >= 0.0 else None
        axis = None if convex_cap is None else convex_cap.axis
        cos = None if convex_cap is None else convex_cap.cos
        if use_cvxpy:
            key = (_cone_socp.bucket_size(len(u)), convex_cap is not None)
            prob = self._problems.get(key)
            if prob is None:
                prob = self._problems[key] = _cone_socp.build_socp(*key)
            out = _cone_socp.solve_socp(prob, u, axis, cos)
        else:
            out = _cone_socp.solve_socp_clarabel(u, axis, cos)
        if out is None:
            return None
        n, t = out
        norm = float(np.linalg.norm(n))
        if t > -HEMISPHERE_MARGIN or norm < 0.5:
            return None
        n = n / norm
        if cap is not None and cap.cos < 0.0 and n @ cap.axis < cap.cos - CAP_TOL:
            return None  # non-convex cap: the relaxation's optimum is not admissible
        return n, t

    def solve(
        self,
        origin: ArrayLike,
        points: ArrayLike,
        allowed: AllowedCone | None = None,
        *,
        method: str = "auto",
    ) -> ConeResult:
        """The widest empty cone at ``origin``; see :func:`best_cone`."""
        if not isinstance(method, str) or method not in SOLVE_METHODS:
            raise UnknownNameError("best-cone method", method, SOLVE_METHODS)
        if allowed is not None and not isinstance(allowed, AllowedCone):
            raise InvalidInputError(
                f"allowed must be an AllowedCone or None, got {type(allowed).__name__}"
            )
        _, u = _unit_directions(origin, points)
        cap = _cap(allowed)
        if len(u) == 0:
            axis = _DEFAULT_AXIS if allowed is None else allowed.axis
            return ConeResult(axis, np.pi, "degenerate")
        used: str
        if method == "global":
            n, used = solve_global(u, cap), "global"
        else:
            out = self._socp(u, cap, use_cvxpy=method == "socp-cvxpy")
            if out is not None:
                n, used = polish(u, out[0], cap), "socp"
            elif method != "auto":
                raise DegenerateError(
                    "the SOCP does not apply: the directions to the points are not in an open "
                    "hemisphere (or the allowed cone holds the optimum at >= 90 deg); use "
                    "method='global' or 'auto'"
                )
            else:
                n, used = solve_global(u, cap), "global"
            if method == "auto" and len(distinct_directions(u)) <= 2:
                used = "degenerate"
        n = n / np.linalg.norm(n)
        ang = angles_to(u, n)
        half = float(ang.min())
        active = np.flatnonzero(ang <= half + ACTIVE_TOL)
        return ConeResult(frozen(n), half, used, active)


_DEFAULT_SOLVER: BestConeSolver | None = None


def best_cone(
    origin: ArrayLike,
    points: ArrayLike,
    *,
    allowed: AllowedCone | None = None,
    method: str = "auto",
) -> ConeResult:
    """The widest cone with vertex ``origin`` containing none of ``points``.

    Solves ``max_{|N|=1, N in allowed} min_i angle(N, u_i)``, ``u_i = (P_i - P_ee)/|P_i - P_ee|``,
    exactly (see the module docstring). A shared :class:`BestConeSolver` is used.

    Parameters
    ----------
    origin : (3,) array_like
        End-effector position ``P_ee`` [m].
    points : (N, 3) array_like
        Touched points [m]; ``N = 0`` gives the allowed axis (or ``+z``) with half-angle π.
    allowed : AllowedCone, optional
        Admissible directions (default: all).
    method : {"auto", "socp", "socp-cvxpy", "global"}
        ``"auto"``: the SOCP (Clarabel's API), else the global method. ``"socp"`` /
        ``"socp-cvxpy"`` (the DPP reference) raise :class:`DegenerateError` where the SOCP
        does not apply.

    Returns
    -------
    ConeResult

    Raises
    ------
    InvalidInputError
        Wrong shapes or non-finite values.
    DegenerateError
        A point coincides with ``origin``.
    UnknownNameError
        An unknown ``method``.
    """
    global _DEFAULT_SOLVER
    if _DEFAULT_SOLVER is None:
        _DEFAULT_SOLVER = BestConeSolver()
    return _DEFAULT_SOLVER.solve(origin, points, allowed, method=method)
