"""Geometric (orthogonal) distance expressions in CasADi SX, by kind name.

Every expression is a function of a minimal vector ``theta``, a reference rotation ``r0``
(3, 3) and local points ``pts`` (B, 3), and returns the (B, 1) column of signed distances in
local units. The formulas belong to the kinds (:meth:`tactile_opt.kinds.PrimitiveKind.distance`,
which receive the CasADi module from here); nothing divides by a curvature or a half-angle, so
the expressions stay finite as the surface flattens.
"""

from __future__ import annotations

from typing import Any

from tactile_opt.fitting._casadi import casadi_module
from tactile_opt.fitting.parameterisations import kind_spec

__all__ = ["cayley_sx", "distance_expr", "frame_columns"]


def cayley_sx(w: Any) -> Any:
    """Cayley rotation of an SX 3-vector (as :func:`tactile_opt.kinds.frames.cayley`)."""
    ca = casadi_module()
    big_w = ca.skew(w)
    return ca.SX.eye(3) + (2.0 / (1.0 + ca.dot(w, w))) * (big_w + big_w @ big_w)


def frame_columns(kind: str, theta: Any, r0: Any) -> Any:
    """The rotated frame ``R0 · C(ω)`` (SX, 3 × 3) of a minimal vector."""
    ca = casadi_module()
    spec = kind_spec(kind)
    comps = []
    j = spec.omega_start
    for free in spec.omega_mask:
        if free:
            comps.append(theta[j])
            j += 1
        else:
            comps.append(ca.SX(0))
    return r0 @ cayley_sx(ca.vertcat(*comps))


def distance_expr(kind: str, theta: Any, r0: Any, pts: Any) -> Any:
    """Signed geometric distances (B, 1) of local points ``pts`` (SX, B × 3).

    Raises
    ------
    UnknownNameError
        ``kind`` is not a registered kind.
    """
    spec = kind_spec(kind)
    return spec.distance(casadi_module(), theta, frame_columns(kind, theta, r0), pts)
