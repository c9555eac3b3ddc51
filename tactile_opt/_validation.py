"""Argument checks shared by the value types (numpy only).

Each helper returns a fresh, read-only float64 array or raises a precise
:class:`~tactile_opt.errors.InvalidInputError` naming the argument.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tactile_opt.errors import DegenerateError, InvalidInputError

FloatArray = NDArray[np.float64]

#: Axes and normals shorter than this are rejected as zero-length.
MIN_NORM = 1e-12


def _as_float(value: ArrayLike, name: str) -> FloatArray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be numeric, got {value!r}") from exc
    return arr


def frozen(arr: FloatArray) -> FloatArray:
    """Return ``arr`` marked read-only (in place) for storage in a frozen value type."""
    arr.setflags(write=False)
    return arr


def as_vector3(value: ArrayLike, name: str) -> FloatArray:
    """Check a 3-vector: shape (3,), all finite. Returns a read-only copy."""
    arr = _as_float(value, name)
    if arr.shape != (3,):
        raise InvalidInputError(f"{name} must have shape (3,), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite, got {arr.tolist()}")
    return frozen(arr)


def as_unit_vector3(value: ArrayLike, name: str) -> FloatArray:
    """Check a direction and normalise it to unit length (non-unit input is accepted and
    normalised; a zero-length vector raises :class:`DegenerateError`)."""
    arr = as_vector3(value, name).copy()
    norm = float(np.linalg.norm(arr))
    if norm < MIN_NORM:
        raise DegenerateError(f"{name} must be non-zero, got {arr.tolist()}")
    if abs(norm - 1.0) > 4.0 * np.finfo(float).eps:  # keep unit input bit-exact
        arr = arr / norm
    return frozen(arr)


def as_points(value: ArrayLike, name: str = "points") -> FloatArray:
    """Check an (N, 3) array of finite points (a single (3,) point is promoted to (1, 3))."""
    arr = _as_float(value, name)
    if arr.ndim == 1 and arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InvalidInputError(f"{name} must have shape (N, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise InvalidInputError(f"{name} must be finite; row {bad} is {arr[bad].tolist()}")
    return arr


def as_directions(value: ArrayLike, name: str = "directions") -> FloatArray:
    """Check (N, 3) directions and normalise each row; zero rows raise DegenerateError."""
    arr = as_points(value, name)
    norms = np.linalg.norm(arr, axis=1)
    if np.any(norms < MIN_NORM):
        bad = int(np.argmax(norms < MIN_NORM))
        raise DegenerateError(f"{name} row {bad} has zero length")
    return arr / norms[:, None]


def as_positive(value: float, name: str) -> float:
    """Check a finite, strictly positive scalar."""
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from exc
    if not np.isfinite(x) or x <= 0.0:
        raise InvalidInputError(f"{name} must be finite and > 0, got {x}")
    return x


def as_nonnegative(value: float, name: str) -> float:
    """Check a finite scalar ``>= 0``."""
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from exc
    if not np.isfinite(x) or x < 0.0:
        raise InvalidInputError(f"{name} must be finite and >= 0, got {x}")
    return x


def as_finite(value: float, name: str) -> float:
    """Check a finite scalar."""
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from exc
    if not np.isfinite(x):
        raise InvalidInputError(f"{name} must be finite, got {x}")
    return x


def as_param_vector(value: ArrayLike, size: int, kind: str) -> FloatArray:
    """Check a parameter vector of a primitive kind: shape (size,), finite."""
    arr = _as_float(value, f"{kind} parameter vector")
    if arr.shape != (size,):
        raise InvalidInputError(
            f"{kind} parameter vector must have shape ({size},), got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{kind} parameter vector must be finite, got {arr.tolist()}")
    return arr
