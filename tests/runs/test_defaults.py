"""The shared ranges: membership, messages, and no coercion of strings or booleans."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_opt.errors import ConfigError, InvalidInputError
from tactile_opt.runs import defaults as d


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_tolerance_range_is_the_open_unit_interval(x: float) -> None:
    assert (x in d.TOLERANCE_RANGE) == (math.isfinite(x) and 0.0 < x < 1.0)


@given(st.integers(min_value=-(2**70), max_value=2**70))
def test_counts_are_integers_from_one(n: int) -> None:
    assert (n in d.COUNT_RANGE) == (n >= 1)
    assert (float(n) in d.COUNT_RANGE) is False  # a float is not a count, even 3.0


@pytest.mark.parametrize("value", [True, False, "0.1", None, [0.1], complex(0.1, 0)])
def test_non_numbers_are_never_in_a_range(value: object) -> None:
    for valid in (d.NOISE_RANGE, d.TOLERANCE_RANGE, d.COUNT_RANGE, d.SEED_RANGE):
        assert value not in valid
        with pytest.raises(InvalidInputError, match="must be"):
            valid.check(value, "x")


@pytest.mark.parametrize(
    ("valid", "text"),
    [
        (d.TOLERANCE_RANGE, "a number in (0, 1)"),
        (d.NOISE_RANGE, "a number in [0, 0.05]"),
        (d.IRREGULARITY_RANGE, "a number in [0, 0.5)"),
        (d.COUNT_RANGE, "an integer >= 1"),
        (d.SEED_RANGE, "an integer >= 0"),
        (d.LENGTH_RANGE, "a number > 0"),
        (d.Range(), "a finite number"),
    ],
)
def test_ranges_describe_themselves(valid: d.Range, text: str) -> None:
    assert str(valid) == text


def test_check_returns_python_numbers_and_raises_the_given_error() -> None:
    import numpy as np

    assert d.COUNT_RANGE.check(np.int64(3), "n") == 3 and type(d.COUNT_RANGE.check(3, "n")) is int
    assert type(d.NOISE_RANGE.check(0, "noise")) is float
    with pytest.raises(ConfigError, match=r"tolerance must be a number in \(0, 1\), got 5"):
        d.TOLERANCE_RANGE.check(5, "tolerance", ConfigError)


def test_choices_and_flags() -> None:
    c = d.Choice(("D", "A"))
    assert c.check("A", "criterion") == "A"
    with pytest.raises(InvalidInputError, match="criterion must be one of D, A, got 'E'"):
        c.check("E", "criterion")
    assert d.Flag().check(True, "f") is True
    with pytest.raises(InvalidInputError, match="f must be true or false, got 1"):
        d.Flag().check(1, "f")
