"""Argument checks of the public boundary (numpy only).

Every public function checks its arguments here, once, before any work is done, and raises an
:class:`~tactile_opt.errors.InvalidInputError` (or a subclass) that names the argument and its
valid range. The rules are the same everywhere:

- **No coercion.** Strings, booleans, ``None`` and complex numbers are never turned into
  numbers (``noise="0.001"``, ``tolerance=True`` and ``max_touches="10"`` are errors); integer
  counts must be integers (``10.0`` is not a count). NumPy scalars and 0-d arrays of a real
  dtype count as numbers.
- **Finite.** NaN and ±inf are rejected, in scalars and in arrays.
- **Bounded.** Coordinates and lengths lie within ±:data:`MAX_COORDINATE` metres, so squares and
  products of a few of them stay finite (no ``OverflowError`` or overflow ``RuntimeWarning``
  downstream), and lengths such as noise levels are at least :data:`MIN_LENGTH`; directions may
  be any finite size and are normalised overflow-safely (:func:`safe_norm`).
- **Real arrays.** Complex arrays are rejected (never silently cast, dropping the imaginary
  part), as are string, boolean and object arrays whose entries are not all real numbers.

Array helpers return a fresh float64 array (read-only where the value type stores it).

Ranges
------
The ranges of the quantities shared by :func:`~tactile_opt.exploration.explore`,
:class:`~tactile_opt.studies.StudyConfig` and the command line are the :class:`Range` constants
below (``NOISE_RANGE`` …), each checked with ``RANGE.check(value, name)``.

Seeds
-----
:func:`as_seed` accepts a non-negative integer (or, where a function says so, a
``numpy.random.SeedSequence``). ``None`` is rejected: every run of the toolkit is reproducible
from its recorded seed, so "fresh OS entropy" is never a default.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tactile_opt._ranges import Range, _integer, _real, _show
from tactile_opt.errors import DegenerateError, InvalidInputError

FloatArray = NDArray[np.float64]

#: Axes and normals shorter than this are rejected as zero-length.
MIN_NORM = 1e-12
#: Largest magnitude of a coordinate, position or length [m] (a million km: beyond it a value is
#: a units mistake, and squares of sums of such values could overflow float64).
MAX_COORDINATE = 1e9
#: Smallest positive length or noise level [m] (a picometre, far below any touch sensor; its
#: square and the squares of residuals divided by it stay within float64).
MIN_LENGTH = 1e-12


# -- ranges -------------------------------------------------------------------------------------
#: Touch noise σ [m]: above 5 cm is a units mistake (millimetres given as metres).
NOISE_RANGE = Range(0.0, 0.05)
#: Relative identification tolerance: strictly between 0 and 1.
TOLERANCE_RANGE = Range(0.0, 1.0, lo_open=True, hi_open=True)
#: Wall irregularity as a fraction of the radius.
IRREGULARITY_RANGE = Range(0.0, 0.5, hi_open=True)
#: Eccentricity of an elliptic bore (0 = circular).
ECCENTRICITY_RANGE = Range(0.0, 1.0, hi_open=True)
#: Counts: touches, motions, trials, workers.
COUNT_RANGE = Range(1, None, integer=True)
#: Seeds of ``numpy.random.SeedSequence``.
SEED_RANGE = Range(0, None, integer=True)
#: Lengths that must be positive [m] (path limits, noise levels a fit assumes, radii).
LENGTH_RANGE = Range(MIN_LENGTH, MAX_COORDINATE)


# -- scalars ------------------------------------------------------------------------------------
def _scalar(value: Any, name: str, ok: Callable[[float], bool], what: str) -> float:
    x = _real(value)
    if x is None:
        raise InvalidInputError(f"{name} must be a number, got {_show(value)}")
    if not (math.isfinite(x) and ok(x)):
        raise InvalidInputError(f"{name} must be {what}, got {x}")
    return x


def as_finite(value: Any, name: str) -> float:
    """Check a finite real scalar (no strings, booleans or complex numbers)."""
    return _scalar(value, name, lambda x: True, "finite")


def as_positive(value: Any, name: str) -> float:
    """Check a finite, strictly positive real scalar."""
    return _scalar(value, name, lambda x: x > 0.0, "finite and > 0")


def as_nonnegative(value: Any, name: str) -> float:
    """Check a finite real scalar ``>= 0``."""
    return _scalar(value, name, lambda x: x >= 0.0, "finite and >= 0")


def as_length(value: Any, name: str) -> float:
    """Check a positive length [m] in ``[MIN_LENGTH, MAX_COORDINATE]``."""
    x = as_positive(value, name)
    if x > MAX_COORDINATE:
        raise InvalidInputError(
            f"{name} must be at most {MAX_COORDINATE:g} m (a units mistake?), got {x}"
        )
    if x < MIN_LENGTH:
        raise InvalidInputError(f"{name} must be at least {MIN_LENGTH:g} m, got {x}")
    return x


def as_count(value: Any, name: str, lo: int = 1) -> int:
    """Check an integer count ``>= lo`` (Python or NumPy integer; never a float or bool)."""
    return Range(lo, None, integer=True).check(value, name)


def as_tolerance(value: Any, name: str = "tolerance") -> float:
    """Check a relative tolerance in ``(0, 1)`` (:data:`TOLERANCE_RANGE`)."""
    return TOLERANCE_RANGE.check(value, name)


def as_noise(value: Any, name: str = "noise") -> float:
    """Check a touch-noise standard deviation [m] in :data:`NOISE_RANGE`."""
    return NOISE_RANGE.check(value, f"{name} [m]")


def as_angle(value: Any, name: str, hi: float = math.pi, *, lo_open: bool = True) -> float:
    """Check an angle [rad] in ``(0, hi]`` (``[0, hi]`` with ``lo_open=False``)."""
    return Range(0.0, hi, lo_open=lo_open).check(value, f"{name} [rad]")


def as_flag(value: Any, name: str) -> bool:
    """Check a boolean (``True``/``False``, or a NumPy bool; never ``0``/``1`` or a string)."""
    if not isinstance(value, bool | np.bool_):
        raise InvalidInputError(f"{name} must be True or False, got {_show(value)}")
    return bool(value)


def as_seed(
    value: Any, name: str = "seed", *, sequence: bool = False
) -> int | np.random.SeedSequence:
    """Check a seed: an integer ``>= 0`` (and a ``numpy.random.SeedSequence`` if ``sequence``).

    ``None`` (fresh OS entropy), negative, fractional, NaN, string and list seeds are rejected,
    so that every run can be reproduced from its recorded seed.
    """
    if sequence and isinstance(value, np.random.SeedSequence):
        return value
    what = "an integer >= 0" + (" or a numpy.random.SeedSequence" if sequence else "")
    seed = _integer(value)
    if seed is None or seed < 0:
        raise InvalidInputError(f"{name} must be {what}, got {_show(value)}")
    return seed


def as_rng(value: Any, name: str = "rng") -> np.random.Generator:
    """Check a ``numpy.random.Generator`` (never ``None``, a seed or the legacy global state)."""
    if not isinstance(value, np.random.Generator):
        raise InvalidInputError(
            f"{name} must be a numpy.random.Generator (numpy.random.default_rng(seed)), "
            f"got {_show(value)}"
        )
    return value


def as_callable(value: Any, name: str) -> Callable[..., Any] | None:
    """Check an optional callable (``None`` passes)."""
    if value is not None and not callable(value):
        raise InvalidInputError(f"{name} must be callable or None, got {_show(value)}")
    return value


def as_instance(value: Any, types: type | tuple[type, ...], name: str, *, optional: bool = True):
    """Check that ``value`` is an instance of ``types`` (or ``None`` when ``optional``)."""
    if (value is None and optional) or isinstance(value, types):
        return value
    names = " or ".join(t.__name__ for t in (types if isinstance(types, tuple) else (types,)))
    names += " or None" if optional else ""
    raise InvalidInputError(f"{name} must be a {names}, got {_show(value)}")


def as_options(value: Any, name: str) -> dict[str, Any]:
    """Check an optional mapping of keyword options (string keys); ``None`` gives ``{}``."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise InvalidInputError(
            f"{name} must be a mapping of option names to values, got {_show(value)}"
        )
    bad = [k for k in value if not isinstance(k, str) or not k.isidentifier()]
    if bad:
        raise InvalidInputError(f"{name} keys must be option names, got {bad[0]!r}")
    return dict(value)


def as_names(value: Any, name: str) -> tuple[str, ...]:
    """Check a non-empty sequence of non-empty strings (a bare string is not a sequence here)."""
    if isinstance(value, str | bytes) or not isinstance(value, list | tuple):
        raise InvalidInputError(f"{name} must be a list or tuple of names, got {_show(value)}")
    if not value:
        raise InvalidInputError(f"{name} must name at least one entry, got none")
    for v in value:
        if not isinstance(v, str) or not v:
            raise InvalidInputError(f"{name} entries must be non-empty strings, got {_show(v)}")
    return tuple(value)


# -- arrays -------------------------------------------------------------------------------------
def _as_float(value: ArrayLike, name: str) -> FloatArray:
    """A float64 copy of a real numeric array; complex, string, bool and object input raise."""
    try:
        arr = value if isinstance(value, np.ndarray) else np.asarray(value)
    except (TypeError, ValueError, OverflowError) as exc:  # ragged or unconvertible
        raise InvalidInputError(f"{name} must be numeric, got {_show(value)}") from exc
    kind = arr.dtype.kind
    if kind == "c":
        raise InvalidInputError(f"{name} must be real numbers, got a complex array")
    if kind == "O":
        flat = [_real(x) for x in arr.reshape(-1)]
        if arr.ndim == 0 or None in flat:
            bad = value if arr.ndim == 0 else arr.reshape(-1)[flat.index(None)]
            raise InvalidInputError(f"{name} must be numeric, got an entry {_show(bad)}")
        return np.array(flat, dtype=np.float64).reshape(arr.shape)
    if kind not in "iuf":
        raise InvalidInputError(f"{name} must be numeric, got dtype {arr.dtype}")
    with np.errstate(over="ignore"):  # a long double beyond float64 becomes inf, caught later
        return np.array(arr, dtype=np.float64)


def _check_finite(arr: FloatArray, name: str, bound: float | None) -> None:
    if not np.all(np.isfinite(arr)):
        at = np.argwhere(~np.isfinite(arr))[0]
        raise InvalidInputError(f"{name} must be finite{_where(arr, at)}")
    if bound is not None and arr.size and float(np.max(np.abs(arr))) > bound:
        at = np.argwhere(np.abs(arr) > bound)[0]
        raise InvalidInputError(
            f"{name} must lie within ±{bound:g} (metres; a units mistake?){_where(arr, at)}"
        )


def _where(arr: FloatArray, at: NDArray[np.intp]) -> str:
    if arr.ndim == 2:
        return f"; row {int(at[0])} is {arr[int(at[0])].tolist()}"
    return f", got {arr.tolist()}" if arr.size <= 8 else f"; entry {tuple(int(i) for i in at)}"


def frozen(arr: FloatArray) -> FloatArray:
    """Return ``arr`` marked read-only (in place) for storage in a frozen value type."""
    arr.setflags(write=False)
    return arr


def safe_norm(arr: ArrayLike, axis: int | None = None) -> Any:
    """Euclidean norm (over all entries, or along ``axis``) scaled by the largest entry, so
    that it neither overflows nor underflows in between (a norm beyond float64 is ``inf``)."""
    a = np.asarray(arr, dtype=np.float64)
    if a.size == 0:
        return np.linalg.norm(a, axis=axis)
    scale = np.max(np.abs(a), axis=axis, keepdims=True)
    scale = np.where(scale > 0, scale, 1.0)
    with np.errstate(over="ignore"):
        out = np.linalg.norm(a / scale, axis=axis, keepdims=True) * scale
    return float(out.reshape(())) if axis is None else np.squeeze(out, axis=axis)


def as_vector3(value: ArrayLike, name: str) -> FloatArray:
    """Check a position 3-vector: shape (3,), finite, within ±:data:`MAX_COORDINATE`.
    Returns a read-only copy."""
    arr = _as_float(value, name)
    if arr.shape != (3,):
        raise InvalidInputError(f"{name} must have shape (3,), got {arr.shape}")
    _check_finite(arr, name, MAX_COORDINATE)
    return frozen(arr)


def as_unit_vector3(value: ArrayLike, name: str) -> FloatArray:
    """Check a direction and normalise it to unit length (non-unit input of any finite size is
    accepted and normalised overflow-safely; a zero-length vector raises
    :class:`DegenerateError`)."""
    arr = _as_float(value, name)
    if arr.shape != (3,):
        raise InvalidInputError(f"{name} must have shape (3,), got {arr.shape}")
    _check_finite(arr, name, None)
    peak = float(np.max(np.abs(arr)))
    if peak < MIN_NORM:
        raise DegenerateError(f"{name} must be non-zero, got {arr.tolist()}")
    scaled = arr / peak
    rel = float(np.linalg.norm(scaled))  # in [1, sqrt(3)]
    if abs(rel * peak - 1.0) > 4.0 * np.finfo(float).eps:  # keep unit input bit-exact
        arr = scaled / rel
    return frozen(arr)


def as_points(
    value: ArrayLike, name: str = "points", *, allow_empty: bool = False
) -> FloatArray:
    """Check an (N, 3) array of finite points within ±:data:`MAX_COORDINATE` (a single (3,)
    point is promoted to (1, 3); with ``allow_empty`` an empty input gives a (0, 3) array)."""
    if value is None:
        raise InvalidInputError(f"{name} must be an (N, 3) array of points, got None")
    arr = _as_float(value, name)
    if arr.ndim == 1 and arr.shape == (3,):
        arr = arr[None, :]
    if allow_empty and arr.size == 0 and (arr.ndim == 1 or arr.shape[-1:] == (3,)):
        return np.empty((0, 3))
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InvalidInputError(f"{name} must have shape (N, 3), got {arr.shape}")
    _check_finite(arr, name, MAX_COORDINATE)
    return arr


def as_directions(value: ArrayLike, name: str = "directions") -> FloatArray:
    """Check (N, 3) directions of any finite size and normalise each row; zero rows raise
    DegenerateError."""
    arr = _as_float(value, name)
    if arr.ndim == 1 and arr.shape == (3,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InvalidInputError(f"{name} must have shape (N, 3), got {arr.shape}")
    _check_finite(arr, name, None)
    peak = np.max(np.abs(arr), axis=1) if len(arr) else np.empty(0)
    if np.any(peak < MIN_NORM):
        bad = int(np.argmax(peak < MIN_NORM))
        raise DegenerateError(f"{name} row {bad} has zero length")
    scaled = arr / peak[:, None]
    return scaled / np.linalg.norm(scaled, axis=1)[:, None]


def as_weights(value: ArrayLike | None, n: int, name: str = "weights") -> FloatArray:
    """Check (n,) finite weights ``>= 0`` (``None``: all ones)."""
    if value is None:
        return np.ones(n)
    w = _as_float(value, name)
    if w.shape != (n,):
        raise InvalidInputError(f"{name} must have shape ({n},) to match points, got {w.shape}")
    _check_finite(w, name, None)
    if np.any(w < 0):
        raise InvalidInputError(f"{name} must be finite and >= 0")
    return w


def as_param_vector(value: ArrayLike, size: int, kind: str) -> FloatArray:
    """Check a parameter vector of a primitive kind: shape (size,), finite, within
    ±:data:`MAX_COORDINATE`."""
    name = f"{kind} parameter vector"
    arr = _as_float(value, name)
    if arr.shape != (size,):
        raise InvalidInputError(f"{name} must have shape ({size},), got {arr.shape}")
    _check_finite(arr, name, MAX_COORDINATE)
    return arr
