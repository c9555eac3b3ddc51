"""Closed-form (algebraic) fits, and a few-step geometric circle fit, used to build
automatic starts (numpy only).

All of them work on *local* points (O(1) coordinates, see :mod:`~tactile_opt.kinds.frames`)
and return ``None`` where the linear system has no valid answer, so a caller can simply try
the next candidate.
"""

from __future__ import annotations

import numpy as np

from tactile_opt._validation import FloatArray

__all__ = [
    "AXIS_SEARCH",
    "axis_frames",
    "circle_algebraic",
    "circles_algebraic",
    "circles_geometric",
    "fibonacci_directions",
    "pca",
    "search_directions",
    "sphere_algebraic",
]

#: Axis directions tried by the cylinder search, as coefficients on the principal directions
#: (e1, e2, e3): the three of them and the diagonals of each pair. On a wide arc (≥ 180°)
#: the depth of the arc can exceed its height, so the axis may be the *smallest* direction.
AXIS_SEARCH = tuple(
    np.array(c, dtype=float) / np.linalg.norm(c)
    for c in (
        (1, 0, 0),
        (0, 1, 0),
        (0, 0, 1),
        (1, 1, 0),
        (1, -1, 0),
        (1, 0, 1),
        (1, 0, -1),
        (0, 1, 1),
        (0, 1, -1),
    )
)


def pca(points: FloatArray, weights: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Weighted centroid (3,), principal standard deviations (3,) descending, and the
    principal directions as columns (3, 3)."""
    w = weights / np.sum(weights)
    m = w @ points
    c = points - m
    cov = (c * w[:, None]).T @ c
    vals, vecs = np.linalg.eigh(cov)
    order = np.argsort(vals)[::-1]
    return m, np.sqrt(np.clip(vals[order], 0.0, None)), vecs[:, order]


def sphere_algebraic(points: FloatArray, weights: FloatArray) -> tuple[FloatArray, float] | None:
    """Kåsa sphere: minimise ``Σ w (|p|² − 2c·p − k)²``; returns ``(centre, radius)`` or None
    if the linear system is singular."""
    a = np.column_stack([2.0 * points, np.ones(len(points))])
    b = np.sum(points**2, axis=1)
    sw = np.sqrt(weights)
    sol, *_ = np.linalg.lstsq(a * sw[:, None], b * sw, rcond=None)
    c, k = sol[:3], sol[3]
    r2 = k + c @ c
    if not np.isfinite(r2) or r2 <= 0:
        return None
    return c, float(np.sqrt(r2))


def circle_algebraic(uv: FloatArray, weights: FloatArray) -> tuple[FloatArray, float] | None:
    """Kåsa circle of 2-D points (N, 2); ``(centre (2,), radius)`` or None."""
    a = np.column_stack([2.0 * uv, np.ones(len(uv))])
    b = np.sum(uv**2, axis=1)
    sw = np.sqrt(weights)
    sol, _, rank, _ = np.linalg.lstsq(a * sw[:, None], b * sw, rcond=None)
    if rank < 3:
        return None
    c, k = sol[:2], sol[2]
    r2 = k + c @ c
    if not np.isfinite(r2) or r2 <= 0:
        return None
    return c, float(np.sqrt(r2))


def fibonacci_directions(n: int) -> FloatArray:
    """``n`` nearly uniform unit vectors on the upper hemisphere (a Fibonacci lattice; an
    axis and its opposite are the same line), shape (n, 3)."""
    i = np.arange(n) + 0.5
    z = i / n
    phi = np.pi * (1.0 + np.sqrt(5.0)) * i
    s = np.sqrt(1.0 - z * z)
    return np.column_stack([s * np.cos(phi), s * np.sin(phi), z])


def search_directions(points: FloatArray, weights: FloatArray, n_lattice: int) -> FloatArray:
    """Candidate axis directions of a point set, shape (9 + n_lattice, 3): the principal
    directions and their pairwise diagonals (:data:`AXIS_SEARCH`), then a Fibonacci lattice of
    ``n_lattice`` directions expressed in the principal frame (so the search is invariant to
    rigid motions of the points)."""
    _, _, e = pca(points, weights)
    coefs = np.vstack([np.array(AXIS_SEARCH), fibonacci_directions(n_lattice)])
    return coefs @ e.T


def axis_frames(axes: FloatArray) -> FloatArray:
    """Rotations (D, 3, 3) with columns ``(n, a, n × a)``: ``a`` the unit ``axes`` (D, 3) and
    ``n`` a perpendicular (vectorised :func:`~tactile_opt.kinds.frames.frame_from_axes` of
    ``(any perpendicular, a)``)."""
    a = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    helper = np.zeros_like(a)
    helper[np.arange(len(a)), np.argmin(np.abs(a), axis=1)] = 1.0
    n = helper - np.sum(helper * a, axis=1, keepdims=True) * a
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return np.stack([n, a, np.cross(n, a)], axis=2)


def circles_algebraic(
    uv: FloatArray, weights: FloatArray, max_condition: float = 1e12
) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """Kåsa circles of D sets of 2-D points at once, ``uv`` (D, N, 2) with shared weights
    (N,): ``(centres (D, 2), radii (D,), ok (D,))``; ``ok`` is False where the normal
    equations are singular (condition above ``max_condition``) or the radius is not real."""
    lhs = np.concatenate([2.0 * uv, np.ones((*uv.shape[:2], 1))], axis=2)
    rhs = np.sum(uv * uv, axis=2)
    normal = np.einsum("dni,n,dnj->dij", lhs, weights, lhs)
    ok = np.linalg.cond(normal) < max_condition
    normal[~ok] = np.eye(3)
    sol = np.linalg.solve(normal, np.einsum("dni,n,dn->di", lhs, weights, rhs)[:, :, None])[..., 0]
    centres = sol[:, :2]
    r2 = sol[:, 2] + np.sum(centres * centres, axis=1)
    ok &= np.isfinite(r2) & (r2 > 0)
    return centres, np.sqrt(np.where(ok, r2, 1.0)), ok


def circles_geometric(
    uv: FloatArray, weights: FloatArray, iterations: int = 10
) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """Geometric circles of D sets of 2-D points ``uv`` (D, N, 2): the Kåsa circles refined
    by ``iterations`` Gauss–Newton steps on ``Σ w (|p − c| − r)²``, all sets at once.

    Kåsa's circle is biased towards small radii on short or thick arcs (an annular sector:
    a torus seen along its axis); the geometric steps remove the bias. Same returns as
    :func:`circles_algebraic`; a set whose steps fail keeps its Kåsa circle.
    """
    centres, radii, ok = circles_algebraic(uv, weights)
    x = np.column_stack([centres, radii])
    for _ in range(iterations):
        d = uv - x[:, None, :2]
        dist = np.maximum(np.linalg.norm(d, axis=2), 1e-300)
        res = dist - x[:, 2:3]
        jac = np.concatenate([-d / dist[..., None], -np.ones((*dist.shape, 1))], axis=2)
        normal = np.einsum("dni,n,dnj->dij", jac, weights, jac) + 1e-12 * np.eye(3)
        grad = np.einsum("dni,n,dn->di", jac, weights, res)
        with np.errstate(invalid="ignore", over="ignore"):
            try:
                step = np.linalg.solve(normal, grad[:, :, None])[..., 0]
            except np.linalg.LinAlgError:
                break
        x = np.where(np.all(np.isfinite(step), axis=1)[:, None], x - step, x)
    good = ok & np.all(np.isfinite(x), axis=1) & (x[:, 2] > 0)
    return np.where(good[:, None], x[:, :2], centres), np.where(good, x[:, 2], radii), ok
