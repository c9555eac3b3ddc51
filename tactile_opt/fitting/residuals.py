"""Geometric (orthogonal) distance expressions in CasADi SX.

The formulas are those of :mod:`tactile_opt.fitting.parameterisations`; every expression is a
function of a minimal vector ``theta``, a reference rotation ``r0`` (3, 3) and local points
``pts`` (B, 3), and returns the (B, 1) column of signed distances in local units. Nothing here
divides by a curvature or a half-angle, so the expressions stay finite as the surface flattens.
"""

from __future__ import annotations

from typing import Any

from tactile_opt.fitting._casadi import casadi_module
from tactile_opt.fitting.parameterisations import kind_spec

__all__ = ["cayley_sx", "distance_expr", "frame_columns"]


def cayley_sx(w: Any) -> Any:
    """Cayley rotation of an SX 3-vector (same formula as :func:`parameterisations.cayley`)."""
    ca = casadi_module()
    big_w = ca.skew(w)
    return ca.SX.eye(3) + (2.0 / (1.0 + ca.dot(w, w))) * (big_w + big_w @ big_w)


def frame_columns(kind: str, theta: Any, r0: Any) -> Any:
    """The rotated frame ``R0 · C(ω)`` (SX, 3 × 3) of a minimal vector."""
    ca = casadi_module()
    spec = kind_spec(kind)
    start = 3 if kind == "torus" else 1
    comps = []
    j = start
    for free in spec.omega_mask:
        if free:
            comps.append(theta[j])
            j += 1
        else:
            comps.append(ca.SX(0))
    return r0 @ cayley_sx(ca.vertcat(*comps))


def _faithful(kappa: Any, f: Any) -> Any:
    """``(√(1 + 2κf) − 1)/κ`` written as ``2f / (1 + √(1 + 2κf))`` (finite at κ = 0)."""
    ca = casadi_module()
    return 2.0 * f / (1.0 + ca.sqrt(ca.fmax(1.0 + 2.0 * kappa * f, 0.0)))


def distance_expr(kind: str, theta: Any, r0: Any, pts: Any) -> Any:
    """Signed geometric distances (B, 1) of local points ``pts`` (SX or MX, B × 3)."""
    ca = casadi_module()
    rot = frame_columns(kind, theta, r0)
    n, a = rot[:, 0], rot[:, 1]
    b = pts.shape[0]
    ones = ca.SX.ones(b, 1)
    if kind == "torus":
        q = pts - ones @ theta[0:3].T
        h = q @ a
        rho2 = ca.sum2(q * q) - h * h
        rho = ca.sqrt(ca.fmax(rho2, 1e-300))
        return ca.sqrt((rho - theta[5]) ** 2 + h * h) - theta[6]
    rho0 = theta[0]
    if kind == "plane":
        return pts @ n - rho0
    q = pts - ones @ (rho0 * n).T
    qn = q @ n
    qq = ca.sum2(q * q)
    if kind == "sphere":
        kappa = theta[3]
        return _faithful(kappa, 0.5 * kappa * qq - qn)
    qa = q @ a
    kappa = theta[4]
    d_cyl = _faithful(kappa, 0.5 * kappa * (qq - qa * qa) - qn)
    if kind == "cylinder":
        return d_cyl
    psi = theta[5]
    return ca.cos(psi) * d_cyl - ca.sin(psi) * qa
