"""Random touch sets and the structural check used to evaluate segmentation (numpy only)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.environments import Environment
from tactile_opt.errors import InvalidInputError
from tactile_opt.segmentation.mapped import MappedPrimitive

__all__ = ["TouchSet", "random_touch_set", "structure_correct"]


@dataclass(frozen=True, eq=False)
class TouchSet:
    """Noisy touches with their ground truth (for evaluation only)."""

    points: FloatArray  # (N, 3) measured [m]
    true_points: FloatArray  # (N, 3) exact wall hits [m]
    labels: np.ndarray  # (N,) wall label of each touch


def random_touch_set(
    env: Environment, n: int, sigma: float, rng: np.random.Generator
) -> TouchSet:
    """``n`` touches: rays cast in uniformly random directions from uniformly random points of
    the free space inside the workspace, kept when the hit is inside the workspace, with
    isotropic Gaussian noise ``sigma`` [m] added to each hit."""
    if int(n) != n or n < 1:
        raise InvalidInputError(f"n must be a positive integer, got {n}")
    ws = env.workspace
    r = ws.outer_radius
    ends = np.vstack([ws.shoulder, ws.shoulder_end])
    lo, hi = ends.min(axis=0) - r, ends.max(axis=0) + r
    pts, labs = [], []
    count = 0
    for _ in range(1000):
        o = rng.uniform(lo, hi, (4 * n, 3))
        o = o[env.contains(o) & ws.contains(o)]
        if o.shape[0] == 0:
            continue
        d = rng.normal(size=o.shape)
        hits = env.cast_rays(o, d)
        ok = hits.hit & ws.contains(np.where(hits.hit[:, None], hits.points, o))
        pts.append(hits.points[ok])
        labs.append(hits.labels[ok])
        count += int(ok.sum())
        if count >= n:
            break
    true = np.vstack(pts)[:n]
    labels = np.concatenate(labs)[:n]
    noisy = true + rng.normal(0.0, sigma, true.shape)
    return TouchSet(noisy, true, labels)


def structure_correct(
    primitives: tuple[MappedPrimitive, ...], expected_kinds: list[str] | tuple[str, ...]
) -> bool:
    """Whether the primitives are exactly the expected multiset of kinds."""
    return Counter(p.kind for p in primitives) == Counter(expected_kinds)
