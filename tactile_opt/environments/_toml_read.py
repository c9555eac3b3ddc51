"""Typed reads of TOML values for environment files (pure Python).

TOML gives strings, booleans, integers, floats, arrays and tables. An environment file must use
the right one for each key: nothing is coerced (``radius = "0.1"`` and ``radius = true`` are
errors, not 0.1 m and 1 m), every number is finite and within :data:`MAX_MAGNITUDE` (so that
squares and norms cannot overflow: ``radius = 1e300`` or ``axis = [0, 0, 1e300]`` are errors).
Every error is an :class:`~tactile_opt.errors.EnvironmentFileError` naming the file and the key.
"""

from __future__ import annotations

import math
from typing import Any

from tactile_opt.errors import EnvironmentFileError

__all__ = ["MAX_MAGNITUDE", "Reader"]

#: Largest magnitude of any number in an environment file [m] (100 km: deeper than any well).
MAX_MAGNITUDE = 1e5

_MISSING = object()


def _type_name(value: object) -> str:
    return {bool: "a boolean", str: "a string", dict: "a table", list: "an array"}.get(
        type(value), type(value).__name__
    )


class Reader:
    """Reads typed values from the tables of one file (``src`` names it in errors)."""

    def __init__(self, src: object) -> None:
        self.src = src

    def fail(self, where: str, message: str) -> EnvironmentFileError:
        """The error to raise for ``where`` (a table or ``table.key``)."""
        return EnvironmentFileError(self.src, where, message)

    def _get(self, table: dict[str, Any], key: str, where: str, default: Any) -> Any:
        if key in table:
            return table[key]
        if default is _MISSING:
            raise self.fail(where, f"missing key {key!r}")
        return default

    def scalar(self, value: Any, where: str) -> float:
        """A finite number (int or float, not a boolean or a string) within the bound."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(where, f"must be a number, got {_type_name(value)} ({value!r})")
        if isinstance(value, int) and abs(value) > MAX_MAGNITUDE:
            raise self.fail(where, f"must be within ±{MAX_MAGNITUDE:g}, got {value}")
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(where, f"must be finite, got {x}")
        if abs(x) > MAX_MAGNITUDE:
            raise self.fail(where, f"must be within ±{MAX_MAGNITUDE:g}, got {x:g}")
        return x

    def number(
        self,
        table: dict[str, Any],
        key: str,
        where: str,
        default: Any = _MISSING,
        *,
        positive: bool = False,
    ) -> Any:
        """``table[key]`` as a float (``default`` when absent; missing and no default: error)."""
        value = self._get(table, key, where, default)
        if value is default and default is not _MISSING:
            return default
        x = self.scalar(value, f"{where}.{key}")
        if positive and not x > 0:
            raise self.fail(f"{where}.{key}", f"must be > 0, got {x:g}")
        return x

    def integer(self, table: dict[str, Any], key: str, where: str, default: Any = _MISSING) -> Any:
        """``table[key]`` as an int (a float or a boolean is an error)."""
        value = self._get(table, key, where, default)
        if value is default and default is not _MISSING:
            return default
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(f"{where}.{key}", f"must be an integer, got {_type_name(value)}")
        return value

    def vector(
        self,
        table: dict[str, Any],
        key: str,
        where: str,
        n: int | None = 3,
        default: Any = _MISSING,
    ) -> Any:
        """``table[key]`` as a list of ``n`` floats (any length when ``n`` is None)."""
        value = self._get(table, key, where, default)
        if value is default and default is not _MISSING:
            return default
        return self.array(value, f"{where}.{key}", n)

    def array(self, value: Any, where: str, n: int | None = 3) -> list[float]:
        """A list of ``n`` finite numbers."""
        if not isinstance(value, list):
            raise self.fail(where, f"must be an array of numbers, got {_type_name(value)}")
        if n is not None and len(value) != n:
            raise self.fail(where, f"must have {n} numbers, got {len(value)}")
        return [self.scalar(v, f"{where}[{i}]") for i, v in enumerate(value)]

    def value(self, value: Any, where: str) -> Any:
        """A number or an array of numbers (the constructor fields of a primitive)."""
        if isinstance(value, list):
            return self.array(value, where, None)
        return self.scalar(value, where)

    def string(self, table: dict[str, Any], key: str, where: str, default: Any = _MISSING) -> Any:
        """``table[key]`` as a str."""
        value = self._get(table, key, where, default)
        if value is default and default is not _MISSING:
            return default
        if not isinstance(value, str):
            raise self.fail(f"{where}.{key}", f"must be a string, got {_type_name(value)}")
        return value

    def boolean(self, table: dict[str, Any], key: str, where: str, default: Any = _MISSING) -> Any:
        """``table[key]`` as a bool (``true`` or ``false`` only)."""
        value = self._get(table, key, where, default)
        if value is default and default is not _MISSING:
            return default
        if not isinstance(value, bool):
            raise self.fail(f"{where}.{key}", f"must be true or false, got {value!r}")
        return value

    def table(self, value: Any, where: str, what: str = "a table") -> dict[str, Any]:
        """``value`` as a table."""
        if not isinstance(value, dict):
            raise self.fail(where, f"must be {what}, got {_type_name(value)}")
        return value

    def keys(self, table: dict[str, Any], allowed: set[str] | frozenset[str], where: str) -> None:
        """No keys but ``allowed``."""
        extra = sorted(set(table) - set(allowed))
        if extra:
            raise self.fail(where, f"unknown key(s) {extra}; valid: {', '.join(sorted(allowed))}")
