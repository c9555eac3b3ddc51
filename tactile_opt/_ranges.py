"""Intervals of valid values, and the number checks behind them (pure Python: no numpy).

:class:`Range` is the one interval type of the toolkit: the shared ranges of
:mod:`tactile_opt._validation` and :mod:`tactile_opt.runs.defaults`, the strategy options and
the command line all check values with it. No coercion: strings, booleans, ``None`` and complex
numbers are never numbers, floats never integers; an integer beyond float range is ±inf (out
of every bounded range) rather than an ``OverflowError``. NumPy scalars count as numbers (they
are registered with :mod:`numbers`; NumPy booleans are not), and so do 0-d arrays of them.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

from tactile_opt.errors import InvalidInputError

__all__ = ["Range"]


def _unwrap(value: Any) -> Any:
    """The scalar inside a 0-d array (duck-typed: this module does not import numpy)."""
    if type(value).__name__ == "ndarray" and getattr(value, "ndim", None) == 0:
        return value[()]
    return value


@dataclass(frozen=True)
class Range:
    """An interval of valid values (``None``: unbounded on that side).

    Parameters
    ----------
    lo, hi : float or None
        Bounds.
    lo_open, hi_open : bool
        Whether the bound itself is excluded.
    integer : bool
        Only integers are valid (never booleans, floats or strings).
    """

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

    def __str__(self) -> str:
        kind = "an integer" if self.integer else "a number"
        if self.lo is not None and self.hi is not None:
            left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
            return f"{kind} in {left}{self.lo:g}, {self.hi:g}{right}"
        if self.lo is not None:
            return f"{kind} {'>' if self.lo_open else '>='} {self.lo:g}"
        if self.hi is not None:
            return f"{kind} {'<' if self.hi_open else '<='} {self.hi:g}"
        return kind if self.integer else "a finite number"

    def __contains__(self, value: object) -> bool:
        try:
            self.check(value, "value")
        except InvalidInputError:
            return False
        return True

    def check(self, value: Any, name: str, error: type[InvalidInputError] = InvalidInputError):
        """``value`` as a Python ``int`` (``integer``) or ``float`` if it lies in the range.

        Raises
        ------
        InvalidInputError
            (or ``error``) naming ``name`` and the range: a value outside it, NaN, ±inf, a
            boolean, a string, ``None``, a complex number or any other non-number.
        """
        x = _integer(value) if self.integer else _real(value)
        ok = x is not None and (self.integer or math.isfinite(x))
        if ok and self.lo is not None:
            ok = x > self.lo if self.lo_open else x >= self.lo
        if ok and self.hi is not None:
            ok = x < self.hi if self.hi_open else x <= self.hi
        if not ok:
            raise error(f"{name} must be {self}, got {_show(value)}")
        return x


def _show(value: Any) -> str:
    try:
        text = repr(value)
    except ValueError:  # an int beyond Python's digit limit for str()
        text = f"<an integer of {value.bit_length()} bits>"
    text = text if len(text) <= 60 else text[:57] + "..."
    number = isinstance(value, numbers.Number) and not isinstance(value, bool)
    return text if number else f"{text} ({type(value).__name__})"


def _real(value: Any) -> float | None:
    """``value`` as a float if it is a real number (never a bool, string or complex)."""
    value = _unwrap(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        return float(value)
    except OverflowError:  # an int beyond float range
        return math.inf if value > 0 else -math.inf


def _integer(value: Any) -> int | None:
    value = _unwrap(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        return None
    return int(value)
