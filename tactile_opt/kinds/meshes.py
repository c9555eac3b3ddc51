"""Parametric patches of surfaces around an axis, for drawing (numpy only)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.kinds.base import Mesh

__all__ = ["axial_mesh", "height_range"]


def height_range(
    support: FloatArray, origin: FloatArray, axis: FloatArray, margin: float
) -> tuple[float, float]:
    """The axial extent ``(lo, hi)`` [m] of the support points from ``origin``, plus margin."""
    h = (support - origin) @ axis if len(support) else np.zeros(1)
    return float(h.min()) - margin, float(h.max()) + margin


def axial_mesh(
    origin: FloatArray,
    axis: FloatArray,
    heights: tuple[float, float],
    section: Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]],
    n: int,
    frame: tuple[FloatArray, FloatArray] | None = None,
) -> Mesh:
    """A patch ``origin + h·axis + x·u + y·v`` over angle ``θ ∈ [0, 2π]`` and ``h`` in
    ``heights``, with the section point ``(x, y) = section(θ, h)`` in the frame ``(u, v)``
    (default: :func:`~tactile_opt.geometry.frames.orthonormal_frame` of the axis)."""
    u, v = orthonormal_frame(axis) if frame is None else frame
    th, hh = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(*heights, max(4, n // 3)))
    x, y = section(th, hh)
    pts = origin + hh[..., None] * axis + x[..., None] * u + y[..., None] * v
    return pts[..., 0], pts[..., 1], pts[..., 2]
