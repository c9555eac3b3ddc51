"""Orthonormal frames and axis conventions (numpy only).

An axis ``a`` and its opposite ``-a`` describe the same line: :func:`canonical_axis` is the one
place where that sign symmetry is resolved, and :func:`axis_angle` measures sign-free angles.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import FloatArray, as_unit_vector3

__all__ = ["axis_angle", "canonical_axis", "orthonormal_frame", "rotation_from_axis"]


def orthonormal_frame(axis: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors ``u, v`` completing ``axis`` to a right-handed frame ``(u, v, axis)``.

    The choice is deterministic: ``u`` is the normalised component of the world basis vector
    least aligned with ``axis``, orthogonal to it.

    Parameters
    ----------
    axis : (3,) array_like
        Any non-zero vector (normalised internally).

    Returns
    -------
    u, v : (3,) ndarray
        Unit vectors with ``u × v = axis``.
    """
    a = as_unit_vector3(axis, "axis")
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(a)))] = 1.0
    u = helper - np.dot(helper, a) * a
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    return u, v


def rotation_from_axis(axis: ArrayLike) -> FloatArray:
    """Rotation matrix ``R = [u v a]`` (columns) mapping local ``z`` to ``axis``.

    Returns
    -------
    (3, 3) ndarray
        Orthonormal, ``det(R) = +1``; local coordinates are ``R.T @ (x - origin)``.
    """
    a = as_unit_vector3(axis, "axis")
    u, v = orthonormal_frame(a)
    return np.column_stack([u, v, a])


def canonical_axis(axis: ArrayLike) -> FloatArray:
    """The representative of ``{a, -a}`` whose largest-magnitude component is positive.

    Ties (equal magnitudes) are broken by the first such component, so the map is a function.
    """
    a = np.array(as_unit_vector3(axis, "axis"))
    i = int(np.argmax(np.abs(a) - 1e-12 * np.arange(3)))
    return a if a[i] > 0 else -a


def axis_angle(a: ArrayLike, b: ArrayLike) -> float:
    """Angle in [0, π/2] between two lines with directions ``a`` and ``b`` (sign-free) [rad]."""
    ua = as_unit_vector3(a, "a")
    ub = as_unit_vector3(b, "b")
    c = min(1.0, abs(float(np.dot(ua, ub))))
    s = float(np.linalg.norm(np.cross(ua, ub)))
    return float(np.arctan2(s, c))
