"""Placing the arm in a drawn fitting: a straight stroke with clearance from the walls (numpy only).

The 4-DOF field system slides the shoulder along a straight prismatic link. In a straight
fitting that is the bore's axis; through a bend it is the longest chord between the two legs'
axes that keeps a clearance from every wall. Clearance is checked with exact membership: every
sample point of the segment, moved by the clearance in any of 26 directions, stays in the free
space.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.environments.workspace import LINK_LENGTHS, Workspace
from tactile_opt.errors import ConfigError

__all__ = ["arm_along", "longest_clear_chord"]

_DIRS = np.array([v for v in itertools.product((-1.0, 0.0, 1.0), repeat=3) if any(v)], dtype=float)
_DIRS /= np.linalg.norm(_DIRS, axis=1, keepdims=True)
#: Points checked along a candidate segment.
_SAMPLES = 24


def _probe_points(a: FloatArray, b: FloatArray, clear: float) -> FloatArray:
    """Sample points of the segment ``a``-``b`` and their shifts by ``clear``, (S·27, 3)."""
    s = np.linspace(0.0, 1.0, _SAMPLES)[:, None]
    pts = a + s * (b - a)
    return np.vstack([pts, (pts[:, None, :] + clear * _DIRS[None]).reshape(-1, 3)])


def is_clear(
    contains: Callable[[FloatArray], np.ndarray], a: FloatArray, b: FloatArray, clear: float
) -> bool:
    """Whether the segment ``a``-``b`` keeps ``clear`` [m] from the walls."""
    return bool(np.all(contains(_probe_points(a, b, clear))))


def longest_clear_chord(
    contains: Callable[[FloatArray], np.ndarray],
    firsts: Sequence[FloatArray],
    seconds: Sequence[FloatArray],
    clear: float,
    *,
    batch: int = 64,
) -> tuple[FloatArray, FloatArray]:
    """The longest segment from a point of ``firsts`` to one of ``seconds`` with clearance
    (candidates checked longest first, ``batch`` at a time in one membership query).

    Raises
    ------
    ConfigError
        If no candidate segment keeps the clearance.
    """
    pairs = sorted(
        ((np.asarray(a), np.asarray(b)) for a in firsts for b in seconds),
        key=lambda ab: -float(np.linalg.norm(ab[1] - ab[0])),
    )
    # the bare segments first (cheap), then the clearance of those inside
    s = np.linspace(0.0, 1.0, _SAMPLES)[None, :, None]
    a_all = np.array([a for a, _ in pairs])[:, None, :]
    b_all = np.array([b for _, b in pairs])[:, None, :]
    bare = contains((a_all + s * (b_all - a_all)).reshape(-1, 3)).reshape(len(pairs), -1)
    pairs = [ab for ab, ok in zip(pairs, bare.all(axis=1), strict=True) if ok]
    per = _SAMPLES * (1 + len(_DIRS))
    for k in range(0, len(pairs), batch):
        chunk = pairs[k : k + batch]
        ok = contains(np.vstack([_probe_points(a, b, clear) for a, b in chunk]))
        clear_rows = ok.reshape(len(chunk), per).all(axis=1)
        if clear_rows.any():
            return chunk[int(np.argmax(clear_rows))]
    raise ConfigError(f"no straight stroke keeps {clear:.3g} m from the walls")


def arm_along(
    a: FloatArray, b: FloatArray, *, start_offset: float = 0.1
) -> tuple[Workspace, FloatArray]:
    """The 4-DOF arm whose shoulder slides from ``a`` to ``b``, and a start point on the
    stroke ``start_offset`` [m] from ``a`` (inside the workspace: more than the inner reach
    from the stroke's far end)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    length = float(np.linalg.norm(b - a))
    axis = (b - a) / length
    ws = Workspace(
        shoulder=a, link_lengths=LINK_LENGTHS, stroke_axis=axis, stroke=length, yaw_axis=axis
    )
    return ws, a + min(start_offset, 0.5 * length) * axis
