"""An independent oracle for the Best Cone: dense sampling of the sphere + local refinement.

The oracle shares no code with the solver: it evaluates ``min_i angle(N, u_i)`` at every point
of a Fibonacci sphere (and, with an allowed cone, a dense ring on its boundary) and refines the
best few samples with SLSQP on the epigraph form ``min t s.t. u_i·N <= t, |N| = 1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial import ConvexHull

#: Oracle sample count (the issue asks for >= 1e5 directions).
N_SAMPLES = 100_000
#: Samples on the allowed cone's boundary circle (spacing 2π/4096 ≈ 0.0015 rad, finer than
#: the sphere's sampling).
N_RING = 4096
#: Rows of the sample matrix per product (keeps each product's memory under ~40 MB at 200 points).
CHUNK = 25_000
#: Best distinct samples refined by SLSQP.
N_REFINE = 4


def fibonacci_sphere(m: int) -> np.ndarray:
    """``m`` near-uniform unit vectors (the golden-angle spiral)."""
    i = np.arange(m) + 0.5
    z = 1.0 - 2.0 * i / m
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def covering_radius(samples: np.ndarray) -> float:
    """Largest angle [rad] from any point of the sphere to its nearest sample.

    It is attained at a Voronoi vertex, i.e. at the normal of a hull facet: the angle to the
    facet's vertices is ``arccos(offset)``, largest for the facet nearest the centre.
    """
    hull = ConvexHull(samples)
    return float(np.arccos(np.min(-hull.equations[:, 3])))


@dataclass(frozen=True)
class SphereOracle:
    """Dense-sampling oracle; ``covering_radius`` bounds how much the samples can miss."""

    samples: np.ndarray
    covering_radius: float

    def _candidates(self, axis: np.ndarray | None, half_angle: float | None) -> np.ndarray:
        if axis is None:
            return self.samples
        keep = self.samples @ axis >= np.cos(half_angle)
        u, v = _frame(axis)
        phi = np.linspace(0.0, 2.0 * np.pi, N_RING, endpoint=False)
        ring = (
            np.cos(half_angle) * axis
            + np.sin(half_angle) * (np.outer(np.cos(phi), u) + np.outer(np.sin(phi), v))
        )
        return np.concatenate([self.samples[keep], ring, axis[None, :]])

    def sampled(self, u: np.ndarray, axis=None, half_angle=None) -> tuple[float, np.ndarray]:
        """Best sampled half-angle [rad] and the ``N_REFINE`` best sample directions."""
        cands = self._candidates(axis, half_angle)
        g = np.concatenate([(cands[k : k + CHUNK] @ u.T).max(axis=1)
                            for k in range(0, len(cands), CHUNK)])
        order = np.argsort(g)
        best = [order[0]]
        for j in order[1:]:  # distinct starts: at least 4 covering radii apart
            if len(best) == N_REFINE:
                break
            if np.all(cands[best] @ cands[j] < np.cos(4 * self.covering_radius)):
                best.append(j)
        return float(np.arccos(np.clip(g[order[0]], -1, 1))), cands[best]

    def refined(self, u: np.ndarray, axis=None, half_angle=None) -> float:
        """Best half-angle [rad] after SLSQP refinement of the best samples (feasible only)."""
        _, starts = self.sampled(u, axis, half_angle)
        best = -np.inf
        for n0 in starts:
            n = _slsqp(u, n0, axis, half_angle)
            if axis is not None and np.arccos(np.clip(n @ axis, -1, 1)) > half_angle:
                n = _into_cap(n, axis, half_angle)
            ang = np.arctan2(np.linalg.norm(np.cross(u, n), axis=1), u @ n).min()
            best = max(best, float(ang))
        return best


def _frame(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    h = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = h - (h @ a) * a
    u /= np.linalg.norm(u)
    return u, np.cross(a, u)


def _into_cap(n: np.ndarray, axis: np.ndarray, half_angle: float) -> np.ndarray:
    """Nearest point of the cap to a unit ``n`` just outside it."""
    perp = n - (n @ axis) * axis
    perp /= np.linalg.norm(perp)
    return np.cos(half_angle) * axis + np.sin(half_angle) * perp


def _slsqp(u, n0, axis, half_angle) -> np.ndarray:
    x0 = np.concatenate([n0, [(u @ n0).max()]])
    cons = [
        {"type": "ineq", "fun": lambda x: x[3] - u @ x[:3],
         "jac": lambda x: np.column_stack([-u, np.ones(len(u))])},
        {"type": "eq", "fun": lambda x: x[:3] @ x[:3] - 1.0,
         "jac": lambda x: np.concatenate([2 * x[:3], [0.0]])[None, :]},
    ]
    if axis is not None:
        c = np.cos(half_angle)
        cons.append({"type": "ineq", "fun": lambda x: np.array([axis @ x[:3] - c]),
                     "jac": lambda x: np.concatenate([axis, [0.0]])[None, :]})
    res = minimize(lambda x: x[3], x0, jac=lambda x: np.array([0, 0, 0, 1.0]),
                   constraints=cons, method="SLSQP", options={"ftol": 1e-14, "maxiter": 200})
    n = res.x[:3]
    return n / np.linalg.norm(n)


@pytest.fixture(scope="session")
def sphere_oracle() -> SphereOracle:
    samples = fibonacci_sphere(N_SAMPLES)
    return SphereOracle(samples, covering_radius(samples))
