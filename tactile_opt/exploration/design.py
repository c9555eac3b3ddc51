r"""The Cramér–Rao floor: the fewest touches any design could need (numpy only).

For a wall with minimal parameters θ (``dof`` of them) and touches at ``x_i`` with noise σ,
one touch's Fisher information is ``F_i = g_iᵀ g_i / σ²`` with ``g_i = ∂d(x_i; θ)/∂θ``. A design
of ``N`` touches with frequencies ``w`` (``w_i = n_i / N``, on the simplex) has information
``N·M(w)``, ``M(w) = Σ w_i F_i``, and by the Cramér–Rao bound every unbiased map has covariance
at least ``(N M(w))⁻¹``. The tolerance becomes required variances (the truth-free rule of
:mod:`~tactile_opt.segmentation.identification`): ``Z95·σ_x <= tol·|x|`` for every named
dimension ``x`` and ``Z95·√tr Σ_n <= tol`` [rad] for a plane's normal ``n`` — one check at a
time, at 95 % each. The rule itself checks every dimension of the map simultaneously, each at
the Šidák-corrected level, and a plane's normal by the largest axis of its confidence ellipse;
whenever the map has at least two checks and no plane (the junction), or at least three
(the generic shape: ``r ≥ 1.96·√2``), every design it accepts also meets the one-at-a-time
form, so the floor below stays a floor for it (a slightly lower one). Each is an
L-criterion ``tr(C_j Σ) <= v_j``, so the design needs

.. math::  N \ge f(w) = \max_j \operatorname{tr}(C_j M(w)^{-1}) / v_j ,

and no design over the candidate points needs fewer than ``min_w f(w)`` touches. For any
weights ``μ`` on the criteria, ``φ_μ(w) = Σ_j μ_j tr(C_j M⁻¹)/v_j`` is convex and at most ``f``,
and convexity gives the certificate (the equivalence theorem's gap)

.. math::  \min_w φ_μ \ge 2 φ_μ(w) - \max_i d_i(w), \quad d_i = g_i M^{-1} C_μ M^{-1} g_iᵀ / σ²,

valid at *any* ``w``. :func:`touch_floor` improves ``w`` by the multiplicative algorithm for
L-optimal designs and keeps the best certificate over a few ``μ``; the floor is
``max(dof, ⌈certificate⌉)``. It ignores the relations a map may impose between walls (a
tangency shares parameters, which can lower the need) and the map's own minimum support.

Candidate points are reachable wall points of the environment, found by casting rays
(:meth:`~tactile_opt.environments.Environment.cast_rays`) from random free, reachable points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._intervals import Z95
from tactile_opt._validation import FloatArray, as_points, as_positive
from tactile_opt.errors import DegenerateError
from tactile_opt.fitting.parameterisations import (
    finite_difference_jacobian,
    kind_spec,
    local_frame,
    minimal_from_primitive,
    natural_from_minimal,
    primitive_from_minimal,
)
from tactile_opt.geometry import Primitive

__all__ = ["CrbFloor", "WallFloor", "crb_floor", "reachable_wall_points", "touch_floor"]



@dataclass(frozen=True)
class WallFloor:
    """The floor of one wall.

    Attributes
    ----------
    label : str
    kind : str
    touches : int
        ``max(dof, ⌈bound⌉)``: no design needs fewer touches on this wall.
    bound : float
        The certified lower bound of ``min_w f(w)`` [touches].
    design : float
        ``f(w)`` at the best design found (an upper estimate of the optimum) [touches].
    dof : int
        Degrees of freedom of the wall's primitive.
    n_candidates : int
        Candidate wall points the design chose from.
    """

    label: str
    kind: str
    touches: int
    bound: float
    design: float
    dof: int
    n_candidates: int


@dataclass(frozen=True)
class CrbFloor:
    """The floor of an environment: one :class:`WallFloor` per wall; ``touches`` their sum."""

    env: str
    tolerance: float
    sigma: float
    walls: tuple[WallFloor, ...]

    @property
    def touches(self) -> int:
        """Fewest touches any design could need to identify every wall [touches]."""
        return int(sum(w.touches for w in self.walls))


def _requirements(
    primitive: Primitive, theta: FloatArray, r0: FloatArray, frame, tolerance: float
) -> tuple[list[FloatArray], list[float]]:
    """The ``C_j`` (dof, dof) and ``v_j`` of the tolerance, in minimal coordinates."""
    kind = primitive.kind
    g = finite_difference_jacobian(lambda t: natural_from_minimal(kind, t, r0, frame), theta)
    mats, limits = [], []
    if kind == "plane":
        gn = g[3:6]
        mats.append(gn.T @ gn)
        limits.append((tolerance / Z95) ** 2)
    for name, i in kind_spec(kind).dimension_index.items():
        value = abs(primitive.dimensions()[name])
        mats.append(np.outer(g[i], g[i]))
        limits.append((tolerance * value / Z95) ** 2)
    return mats, limits


def touch_floor(
    primitive: Primitive,
    candidates: ArrayLike,
    sigma: float,
    tolerance: float,
    *,
    label: str = "",
    iterations: int = 300,
) -> WallFloor:
    """The fewest touches on ``primitive`` any design over ``candidates`` could need.

    Parameters
    ----------
    primitive : Primitive
        The true wall.
    candidates : (K, 3) array_like
        Points where it can be touched [m] (projected onto it first).
    sigma : float
        Touch noise standard deviation [m].
    tolerance : float
        Relative tolerance (see the module docstring).
    label : str
        Name of the wall, for the result.
    iterations : int
        Multiplicative-algorithm iterations per criterion weighting.

    Returns
    -------
    WallFloor

    Raises
    ------
    DegenerateError
        The candidates cannot determine the primitive (singular information).
    """
    sigma = as_positive(sigma, "sigma")
    tolerance = as_positive(tolerance, "tolerance")
    pts = primitive.project(as_points(candidates, "candidates"))
    kind = primitive.kind
    frame = local_frame(pts, np.ones(len(pts)))
    theta, r0 = minimal_from_primitive(primitive, frame)
    jac = finite_difference_jacobian(
        lambda t: primitive_from_minimal(kind, t, r0, frame).signed_distance(pts), theta, 1e-6
    )
    rows = jac / sigma  # (K, dof): F_i = rows_i rows_iᵀ
    mats, limits = _requirements(primitive, theta, r0, frame, tolerance)
    dof = theta.size
    if np.linalg.matrix_rank(rows.T @ rows) < dof:
        raise DegenerateError(f"the {len(pts)} candidate points do not determine the {kind}")

    def info(w: FloatArray) -> FloatArray:
        return (rows * w[:, None]).T @ rows

    def criteria(w: FloatArray) -> FloatArray:
        inv = np.linalg.inv(info(w))
        return np.array([np.trace(c @ inv) / v for c, v in zip(mats, limits, strict=True)])

    best_bound, best_design = 0.0, math.inf
    mu = np.full(len(mats), 1.0 / len(mats))
    for _ in range(4):  # a few criterion weightings, the binding criteria emphasised
        cmu = sum(m * c / v for m, c, v in zip(mu, mats, limits, strict=True))
        w = np.full(len(pts), 1.0 / len(pts))
        for _ in range(iterations):
            inv = np.linalg.inv(info(w))
            a = rows @ inv
            d = np.einsum("ij,jk,ik->i", a, cmu, a)
            phi = float(np.trace(cmu @ inv))
            best_bound = max(best_bound, 2.0 * phi - float(d.max()))
            w = w * np.sqrt(np.maximum(d, 0.0) / phi)
            w /= w.sum()
        f = criteria(w)
        best_design = min(best_design, float(f.max()))
        mu = f / f.sum()
    touches = max(dof, math.ceil(best_bound - 1e-9))
    return WallFloor(label, kind, int(touches), float(best_bound), best_design, dof, len(pts))


def reachable_wall_points(
    env, rng: np.random.Generator, *, n_origins: int = 200, n_directions: int = 64
) -> dict[str, FloatArray]:
    """Reachable wall points of ``env`` by wall label, shape (K_label, 3) each [m].

    Rays along ``n_directions`` random directions are cast from each of ``n_origins`` random
    points that are in the free space and the workspace; hits the workspace contains are
    kept (exact hits from :meth:`Environment.cast_rays`).
    """
    ws = env.workspace
    ends = np.vstack([ws.shoulder, ws.shoulder_end])
    lo, hi = ends.min(axis=0) - ws.outer_radius, ends.max(axis=0) + ws.outer_radius
    origins = np.empty((0, 3))
    for _ in range(50):
        p = rng.uniform(lo, hi, size=(4 * n_origins, 3))
        p = p[env.contains(p) & ws.contains(p)]
        origins = np.vstack([origins, p])[:n_origins]
        if len(origins) >= n_origins:
            break
    d = rng.normal(size=(len(origins) * n_directions, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.repeat(origins, n_directions, axis=0)
    hits = env.cast_rays(o, d)
    ok = np.asarray(hits.hit, dtype=bool)
    pts = np.asarray(hits.points)[ok]
    labels = np.asarray(hits.labels)[ok]
    keep = ws.contains(pts)
    return {
        str(lab): pts[keep & (labels == lab)]
        for lab in env.ground_truth
        if np.any(keep & (labels == lab))
    }


def crb_floor(
    env,
    tolerance: float = 0.01,
    sigma: float = 0.001,
    *,
    seed: int = 0,
    max_candidates: int = 1500,
) -> CrbFloor:
    """The Cramér–Rao floor of ``env`` (see the module docstring).

    Parameters
    ----------
    env : Environment
    tolerance : float
        Relative tolerance (1 %).
    sigma : float
        Touch noise [m].
    seed : int
        Seeds the candidate sampling.
    max_candidates : int
        Candidate points per wall (a random subset of the reachable hits).
    """
    rng = np.random.default_rng(seed)
    cands = reachable_wall_points(env, rng)
    walls = []
    for label, truth in env.ground_truth.items():
        pts = cands.get(label, np.empty((0, 3)))
        if len(pts) > max_candidates:
            pts = pts[rng.choice(len(pts), max_candidates, replace=False)]
        walls.append(touch_floor(truth, pts, sigma, tolerance, label=label))
    return CrbFloor(env.name, float(tolerance), float(sigma), tuple(walls))
