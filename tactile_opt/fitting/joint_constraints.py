"""The equality constraints of the joint fits (CasADi SX expressions, no solver).

Each is written as *regular* equalities on the centres ``C = (ρ + 1/κ) n`` and frame vectors
``(n, a, b)`` of the groups' minimal parameters, so that its Jacobian has full rank at the
solution (:mod:`~tactile_opt.fitting.constrained`, which solves them).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from tactile_opt.fitting._casadi import casadi_module
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.fitting.residuals import frame_columns

__all__ = ["CONSTRAINTS", "Constraint"]


def _centre(kind: str, theta: Any, r0: Any) -> tuple[Any, Any]:
    """Centre and frame (3 × 3) of a minimal vector: ``(ρ + 1/κ) n`` for a sphere, cylinder or
    cone (its reference section), ``θ[0:3]`` for a torus."""
    rot = frame_columns(kind, theta, r0)
    if kind == "torus":
        return theta[0:3], rot
    kappa = theta[kind_spec(kind).curvature_index]
    return (theta[0] + 1.0 / kappa) * rot[:, 0], rot


def _tangent(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    ca = casadi_module()
    cs, _ = _centre("sphere", th[0], r0[0])
    cc, rc = _centre("cylinder", th[1], r0[1])
    diff = cs - cc
    return ca.vertcat(th[0][3] - th[1][4], ca.dot(diff, rc[:, 0]), ca.dot(diff, rc[:, 2]))


def _coaxial(kinds: tuple[str, str]) -> Callable[[Sequence[Any], Sequence[Any]], Any]:
    """Both axis lines the same: the second axis and the centres' offset are perpendicular to
    the first group's ``n`` and ``b`` (4 equations; a cylinder or a cone second)."""

    def expr(th: Sequence[Any], r0: Sequence[Any]) -> Any:
        ca = casadi_module()
        c1, f1 = _centre(kinds[0], th[0], r0[0])
        c2, f2 = _centre(kinds[1], th[1], r0[1])
        a2, diff = f2[:, 1], c2 - c1
        return ca.vertcat(
            ca.dot(a2, f1[:, 0]), ca.dot(a2, f1[:, 2]),
            ca.dot(diff, f1[:, 0]), ca.dot(diff, f1[:, 2]),
        )

    return expr


def _torus_tangent(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    """A cylinder tangent to a torus at one end of its bend (4 equations): the tube radius is
    the cylinder's, ``(r κ)² = 1``; the cylinder axis lies in the torus's equatorial plane,
    ``a_c·a_t = 0`` and ``(C_c − C_t)·a_t = 0``; and it is at distance ``R`` from the torus
    centre, ``((C_t − C_c)·(a_t × a_c))² = R²``, so it touches the centre circle."""
    ca = casadi_module()
    cc, fc = _centre("cylinder", th[0], r0[0])
    ct, ft = _centre("torus", th[1], r0[1])
    a_c, a_t = fc[:, 1], ft[:, 1]
    lever = ca.dot(ct - cc, ca.cross(a_t, a_c))
    return ca.vertcat(
        (th[1][6] * th[0][4]) ** 2 - 1.0,
        ca.dot(a_c, a_t),
        ca.dot(cc - ct, a_t),
        lever * lever - th[1][5] ** 2,
    )


def _intersecting(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    ca = casadi_module()
    c1, f1 = _centre("cylinder", th[0], r0[0])
    c2, f2 = _centre("cylinder", th[1], r0[1])
    return ca.dot(c2 - c1, ca.cross(f1[:, 1], f2[:, 1]))


def _perpendicular(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    ca = casadi_module()
    n_p = frame_columns("plane", th[0], r0[0])[:, 0]
    _, fc = _centre("cylinder", th[1], r0[1])
    return ca.vertcat(ca.dot(n_p, fc[:, 0]), ca.dot(n_p, fc[:, 2]))


def _reducer(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    """Both pipes of a taper on its axis line: :func:`_coaxial` for (pipe 1, cone) and
    (pipe 2, cone), 8 equations (each edge is where the cone's radius is that pipe's)."""
    ca = casadi_module()
    pair = _coaxial(("cylinder", "cone"))
    return ca.vertcat(pair((th[0], th[1]), (r0[0], r0[1])), pair((th[2], th[1]), (r0[2], r0[1])))


def _eccentric_reducer(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    """Two parallel pipes internally tangent along a line ``ℓ`` (the flat side of an
    eccentric reducer) and a taper with ``ℓ`` as a generatrix (7 equations):

    * the second pipe's axis parallel to the first's ``a₁``: ``a₂·n₁ = a₂·b₁ = 0``;
    * the axes ``|R₁ − R₂|`` apart: ``|w⊥|² = (1/κ₁ − 1/κ₂)²`` with ``w = C₂ − C₁``;
    * the cone's apex ``A = C_k − a_k / (κ_k tan ψ)`` on ``ℓ``, the line along ``a₁`` through
      the pipes' tangent point ``T = (κ₂ C₂ − κ₁ C₁) / (κ₂ − κ₁)`` (their external homothety
      centre): ``(A − T)·n₁ = (A − T)·b₁ = 0``;
    * the cone's axis in the plane of ``ℓ`` and both pipe axes, ``a_k·(a₁ × w) = 0``, at the
      half-angle from ``ℓ``: ``(a_k·a₁)² = cos² ψ``, so ``ℓ`` lies on the cone (and the cone
      is tangent to both pipes along it)."""
    ca = casadi_module()
    c1, f1 = _centre("cylinder", th[0], r0[0])
    ck, fk = _centre("cone", th[1], r0[1])
    c2, f2 = _centre("cylinder", th[2], r0[2])
    k1, k2, kk, psi = th[0][4], th[2][4], th[1][4], th[1][5]
    n1, a1, b1 = f1[:, 0], f1[:, 1], f1[:, 2]
    a2, ak = f2[:, 1], fk[:, 1]
    w = c2 - c1
    wn, wb = ca.dot(w, n1), ca.dot(w, b1)
    touch = (k2 * c2 - k1 * c1) / (k2 - k1)
    off = ck - ak / (kk * ca.tan(psi)) - touch
    gap = 1.0 / k1 - 1.0 / k2
    tilt = ca.dot(ak, a1)
    return ca.vertcat(
        ca.dot(a2, n1), ca.dot(a2, b1),
        wn * wn + wb * wb - gap * gap,
        ca.dot(off, n1), ca.dot(off, b1),
        ca.dot(ak, ca.cross(a1, w)),
        tilt * tilt - ca.cos(psi) ** 2,
    )


def _elbow(th: Sequence[Any], r0: Sequence[Any]) -> Any:
    """Both legs of a bend tangent to it: :func:`_torus_tangent` for (leg 1, torus) and
    (leg 2, torus), 8 equations."""
    ca = casadi_module()
    return ca.vertcat(
        _torus_tangent((th[0], th[1]), (r0[0], r0[1])),
        _torus_tangent((th[2], th[1]), (r0[2], r0[1])),
    )


@dataclass(frozen=True)
class Constraint:
    """A joint fit's point-group kinds, its number of equations and their expression."""

    kinds: tuple[str, ...]
    n_eq: int
    expr: Callable[[Sequence[Any], Sequence[Any]], Any]


#: The constrained problems by name.
CONSTRAINTS: dict[str, Constraint] = {
    "sphere-tangent-cylinder": Constraint(("sphere", "cylinder"), 3, _tangent),
    "coaxial-cylinders": Constraint(("cylinder", "cylinder"), 4, _coaxial(("cylinder",) * 2)),
    "cylinder-coaxial-cone": Constraint(("cylinder", "cone"), 4, _coaxial(("cylinder", "cone"))),
    "cylinder-tangent-torus": Constraint(("cylinder", "torus"), 4, _torus_tangent),
    "elbow": Constraint(("cylinder", "torus", "cylinder"), 8, _elbow),
    "reducer": Constraint(("cylinder", "cone", "cylinder"), 8, _reducer),
    "eccentric-reducer": Constraint(("cylinder", "cone", "cylinder"), 7, _eccentric_reducer),
    "intersecting-cylinders": Constraint(("cylinder", "cylinder"), 1, _intersecting),
    "plane-perpendicular-cylinder": Constraint(("plane", "cylinder"), 2, _perpendicular),
}
