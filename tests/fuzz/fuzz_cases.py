"""Strategies and the guard shared by the fuzz tests of the public API.

:func:`guarded` calls a public function under a per-example time limit (``SIGALRM``:
hypothesis's deadline only reports) while recording warnings. The property every fuzz test
states: the call raises a typed :class:`~tactile_opt.errors.TactileOptError` or returns a valid
result whose numbers are all finite — never a raw exception, an overflow or complex-cast
warning, a silent NaN or a hang.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import signal
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from hypothesis import strategies as st

from tactile_opt.errors import TactileOptError

#: ``HYPOTHESIS_PROFILE=thorough`` multiplies every fuzz test's example budget by this.
THOROUGH = os.environ.get("HYPOTHESIS_PROFILE") == "thorough"


def budget(n: int) -> int:
    """Examples of a fuzz test: ``n`` in the default run (seconds), 10 n when thorough."""
    return 10 * n if THOROUGH else n


class _Hang(BaseException):
    """Raised by the alarm (a BaseException, so no ``except Exception`` in the code swallows it)."""


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise ``_Hang`` in this (main) thread after ``seconds`` of wall time."""

    def alarm(signum: int, frame: Any) -> None:
        raise _Hang

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


_BAD_WARNINGS = (RuntimeWarning, np.exceptions.ComplexWarning)


def guarded(
    fn: Callable[..., Any],
    *args: Any,
    limit: float = 60.0,
    skip: frozenset[str] = frozenset(),
    tolerate: tuple[type[Exception], ...] = (),
    tolerate_warnings: tuple[type[Warning], ...] = (),
    **kwargs: Any,
) -> Any:
    """``fn(*args, **kwargs)``: its result, or the :class:`TactileOptError` it raised.

    Any other exception propagates (the fuzz test fails on it); a call that runs longer than
    ``limit`` seconds, emits a RuntimeWarning / ComplexWarning or returns a non-finite number
    (outside the fields named in ``skip``, which the caller checks itself) fails with an
    AssertionError. Exceptions of the types in ``tolerate`` are returned like typed errors,
    and warnings of the categories in ``tolerate_warnings`` pass: only for known defects in
    another area's code, each pinned as a strict xfail.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            with time_limit(limit):
                try:
                    out = fn(*args, **kwargs)
                except TactileOptError as exc:
                    out = exc
                except tolerate as exc:
                    return exc
        except _Hang:
            raise AssertionError(f"{fn.__name__} gave no answer within {limit} s") from None
    bad = [
        w
        for w in caught
        if issubclass(w.category, _BAD_WARNINGS) and not issubclass(w.category, tolerate_warnings)
    ]
    assert not bad, f"{fn.__name__} warned: {bad[0].category.__name__}: {bad[0].message}"
    if not isinstance(out, TactileOptError):
        assert_finite(out, skip=skip)
    return out


def assert_finite(
    value: Any, where: str = "result", depth: int = 0, skip: frozenset[str] = frozenset()
) -> None:
    """Every float in ``value`` (arrays, dataclass fields, mappings, sequences) is finite,
    except in the (nested) fields named in ``skip``."""
    if depth > 6 or value is None or isinstance(value, str | bytes | bool):
        return
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            assert np.all(np.isfinite(value)), f"{where} has non-finite entries"
        return
    if isinstance(value, float | np.floating):
        assert math.isfinite(value), f"{where} is {value}"
        return
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            if not f.name.startswith("_") and f.name not in skip:
                assert_finite(getattr(value, f.name), f"{where}.{f.name}", depth + 1, skip)
    elif isinstance(value, dict):
        for k, v in value.items():
            assert_finite(v, f"{where}[{k!r}]", depth + 1, skip)
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value[:50]):
            assert_finite(v, f"{where}[{i}]", depth + 1, skip)


# -- scalars ------------------------------------------------------------------------------------
#: Values a script gone wrong passes where a number belongs.
JUNK = (
    math.nan, math.inf, -math.inf, -1.0, 0.0, -0.0, 1e300, -1e300, 1e-300, 10**400, 5e-324,
    "0.001", "abc", "", "nan", True, False, None, 1 + 2j, complex(0.1, 0.0), [1, 2], (0.1,),
    {"a": 1}, b"1", np.float64("nan"), np.float32("inf"), np.array([1.0, 2.0]), np.bool_(True),
    np.complex128(1.0), object(),
)  # fmt: skip


def scalars(valid: st.SearchStrategy | None = None) -> st.SearchStrategy:
    """Junk, any float, any integer, short text, complex numbers, and (optionally) valid values."""
    parts = [
        st.sampled_from(JUNK),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-(10**20), 10**20),
        st.text(max_size=4),
        st.complex_numbers(max_magnitude=10.0),
    ]
    if valid is not None:
        parts = [valid, valid, *parts]  # valid values about as often as junk
    return st.one_of(parts)


# -- arrays -------------------------------------------------------------------------------------
_SCALES = (1e-300, 1e-12, 1e-3, 1.0, 1e3, 1e9, 1.5e9, 1e12, 1e300)
_POISON = (math.nan, math.inf, -math.inf, 1e308, -1e308, 1e200)


@st.composite
def real_arrays(draw: st.DrawFn, shape: tuple[int, ...]) -> np.ndarray:
    """Random real arrays at any scale, sometimes with one NaN/inf/huge entry."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    arr = rng.standard_normal(shape) * draw(st.sampled_from(_SCALES))
    arr = arr + draw(st.sampled_from((0.0, 0.0, 1.0, 1e6, 1e9)))  # an offset from the origin
    if arr.size and draw(st.booleans()) and draw(st.booleans()):
        arr.flat[draw(st.integers(0, arr.size - 1))] = draw(st.sampled_from(_POISON))
    return arr


def bad_arrays(cols: int = 3) -> st.SearchStrategy:
    """Array-likes of every bad class: complex, object, string, bool, ragged, wrong shape,
    empty, long-double overflow, None, scalars, mappings."""
    n = st.integers(0, 12)
    return st.one_of(
        n.flatmap(lambda k: real_arrays((k, cols))).map(lambda a: a + 1j),
        n.flatmap(lambda k: real_arrays((k, cols))).map(lambda a: a.astype(complex)),
        n.map(lambda k: [[0.1] * cols] * k + [[None] * cols]),
        n.map(lambda k: [["0.1"] * cols] * (k + 1)),
        n.map(lambda k: np.ones((k + 1, cols), dtype=bool)),
        st.just([[0.0] * cols, [0.0] * (cols - 1)]),
        n.flatmap(lambda k: real_arrays((k, cols + 1))),
        n.flatmap(lambda k: real_arrays((k, cols, 1))),
        st.sampled_from(((), (cols - 1,), (2, 2), (1, 1, 1))).flatmap(real_arrays),
        st.sampled_from(([], [[]], np.empty((0, cols)), np.empty(0), np.empty((cols, 0)))),
        st.just(np.full((4, cols), np.longdouble("1e400"))),
        st.sampled_from((None, 0.1, "points", {"x": 1}, b"\x00" * 24, object())),
        n.map(lambda k: np.array([[0.1] * cols] * (k + 1), dtype=object)),
    )


def point_sets(max_rows: int = 30) -> st.SearchStrategy:
    """Mostly real (N, 3) arrays at any scale (some poisoned), else a bad array."""
    good = st.integers(0, max_rows).flatmap(lambda k: real_arrays((k, 3)))
    lists = good.map(lambda a: a.tolist())
    ints = st.integers(1, max_rows).map(lambda k: np.arange(3 * k).reshape(k, 3) % 7)
    return st.one_of(good, good, lists, ints, bad_arrays())


def vectors() -> st.SearchStrategy:
    """3-vectors: real at any scale, zero, or bad."""
    return st.one_of(
        real_arrays((3,)), real_arrays((3,)), st.just(np.zeros(3)), st.just([0.0, 0.0, 1e300]),
        bad_arrays().map(lambda a: a[0] if isinstance(a, list) and a else a),
    )  # fmt: skip
