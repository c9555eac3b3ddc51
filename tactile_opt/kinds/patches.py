"""Random partial patches of a kind, for tests and benchmarks (numpy only).

Every kind draws its own (:meth:`~tactile_opt.kinds.PrimitiveKind.random_patch`): random
bore-sized dimensions, a random pose and a random partial coverage of the surface, the way a
probe sees a wall (a few touches on part of it). All randomness comes from the given
``numpy.random.Generator``.
"""

from __future__ import annotations

import numpy as np

from tactile_opt._validation import FloatArray

__all__ = ["POSE_SPREAD", "random_pose", "random_rotation"]

#: Standard deviation of the random translation of a patch [m].
POSE_SPREAD = 0.3


def random_rotation(rng: np.random.Generator) -> FloatArray:
    """A rotation drawn uniformly (Haar measure), shape (3, 3)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def random_pose(rng: np.random.Generator) -> tuple[FloatArray, FloatArray]:
    """A random rigid motion ``(rotation (3, 3), translation (3,) [m])``."""
    return random_rotation(rng), rng.normal(0.0, POSE_SPREAD, 3)
