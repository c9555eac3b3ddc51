"""The shared validators of the public boundary: no coercion, finite, bounded, real arrays, and
the same ranges as StudyConfig."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_opt import _validation as v
from tactile_opt.errors import ConfigError, DegenerateError, InvalidInputError
from tactile_opt.studies import StudyConfig


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: v.as_positive("0.1", "x"), "x must be a number, got '0.1' \\(str\\)"),
        (lambda: v.as_positive(True, "x"), "x must be a number, got True \\(bool\\)"),
        (lambda: v.as_positive(None, "x"), "x must be a number, got None"),
        (lambda: v.as_positive(1 + 0j, "x"), "x must be a number, got \\(1\\+0j\\)"),
        (lambda: v.as_positive(math.nan, "x"), "x must be finite and > 0, got nan"),
        (lambda: v.as_positive(10**400, "x"), "x must be finite and > 0, got inf"),
        (lambda: v.as_nonnegative(-1, "x"), "x must be finite and >= 0, got -1.0"),
        (lambda: v.as_finite(np.array([1.0, 2.0]), "x"), "x must be a number"),
        (lambda: v.as_length(2e9, "x"), "x must be at most 1e\\+09 m"),
        (lambda: v.as_count(10.0, "n"), "n must be an integer >= 1, got 10.0"),
        (lambda: v.as_count("10", "n"), "n must be an integer >= 1, got '10' \\(str\\)"),
        (lambda: v.as_count(np.bool_(True), "n"), "n must be an integer >= 1"),
        (lambda: v.as_count(0, "n"), "n must be an integer >= 1, got 0"),
        (lambda: v.as_tolerance(1.0), "tolerance must be a number in \\(0, 1\\), got 1.0"),
        (lambda: v.as_noise(0.06), "noise \\[m\\] must be a number in \\[0, 0.05\\], got 0.06"),
        (lambda: v.as_angle(4.0, "a"), "a \\[rad\\] must be a number in \\(0, 3.14159\\]"),
        (lambda: v.as_flag(1, "f"), "f must be True or False, got 1"),
        (lambda: v.as_seed(None), "seed must be an integer >= 0, got None"),
        (lambda: v.as_seed(np.random.SeedSequence(1)), "seed must be an integer >= 0, got"),
        (lambda: v.as_rng(0), "rng must be a numpy.random.Generator"),
        (lambda: v.as_callable(5, "cb"), "cb must be callable or None, got 5"),
        (lambda: v.as_options([("a", 1)], "o"), "o must be a mapping of option names"),
        (lambda: v.as_options({"a b": 1}, "o"), "o keys must be option names, got 'a b'"),
        (lambda: v.as_names("abc", "k"), "k must be a list or tuple of names"),
        (lambda: v.as_names([], "k"), "k must name at least one entry"),
        (lambda: v.as_names(["a", 3], "k"), "k entries must be non-empty strings, got 3"),
    ],
)  # fmt: skip
def test_scalar_refusals(call, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        call()


def test_scalar_acceptances() -> None:
    assert v.as_positive(np.float32(0.5), "x") == 0.5
    assert v.as_positive(np.array(0.25), "x") == 0.25  # a 0-d real array is a number
    assert v.as_count(np.int64(3), "n") == 3 and type(v.as_count(np.int64(3), "n")) is int
    assert v.as_seed(2**70) == 2**70 and v.as_seed(np.uint8(3)) == 3
    seq = np.random.SeedSequence(5)
    assert v.as_seed(seq, sequence=True) is seq
    assert v.as_angle(0.0, "a", lo_open=False) == 0.0
    assert v.as_options(None, "o") == {} and v.as_flag(np.bool_(False), "f") is False
    assert 0.5 in v.TOLERANCE_RANGE and "0.5" not in v.TOLERANCE_RANGE
    assert str(v.COUNT_RANGE) == "an integer >= 1" and str(v.Range()) == "a finite number"


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (np.ones((4, 3)) + 1j, "points must be real numbers, got a complex array"),
        ([[0.1, 0.2, None]], "points must be numeric, got an entry None"),
        ([["0.1", "0.2", "0.3"]], "points must be numeric, got dtype <U3"),
        (np.ones((2, 3), dtype=bool), "points must be numeric, got dtype bool"),
        ([[0.0, 0.0, 0.0], [0.0, 0.0]], "points must be numeric"),
        (np.array([[0.1, 0.2, 0.3]], dtype=object), None),  # real entries: accepted
        (np.full((2, 3), np.longdouble("1e400")), "points must be finite; row 0 is"),
        ([[0.0, 0.0, 10**400]], "points must be finite; row 0 is"),
        ([[0.0, 0.0, 2e9]], "points must lie within ±1e\\+09 \\(metres"),
        (np.ones((2, 4)), "points must have shape \\(N, 3\\), got \\(2, 4\\)"),
        ([], "points must have shape \\(N, 3\\), got \\(0,\\)"),
        (None, "points must be an \\(N, 3\\) array of points, got None"),
        ({"x": 1}, "points must be numeric"),
    ],
)  # fmt: skip
def test_array_classes(value, message) -> None:
    if message is None:
        assert v.as_points(value).dtype == np.float64
        return
    with pytest.raises(InvalidInputError, match=message):
        v.as_points(value)


def test_empty_points_where_allowed() -> None:
    for empty in ([], np.empty((0, 3)), np.empty(0)):
        assert v.as_points(empty, allow_empty=True).shape == (0, 3)
    with pytest.raises(InvalidInputError):
        v.as_points(np.empty((3, 0)), allow_empty=True)


@given(
    st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda t: max(map(abs, t)) > 1e-3),
    st.sampled_from([1e-8, 1e-3, 1.0, 1e9, 1e200, 1e300, 1.7e308]),  # peak >= 1e-11 > MIN_NORM
)
def test_directions_of_any_size_normalise_without_overflow(direction, scale) -> None:
    raw = np.array(direction) * scale
    unit = v.as_unit_vector3(raw, "axis")
    assert abs(float(np.linalg.norm(unit)) - 1.0) < 4e-16
    assert np.allclose(unit, np.array(direction) / np.linalg.norm(direction), atol=1e-15)
    rows = v.as_directions(np.vstack([raw, -raw]))
    assert np.allclose(rows, [unit, -unit], atol=1e-15)
    assert math.isclose(v.safe_norm(raw), scale * float(np.linalg.norm(direction)), rel_tol=1e-14)


def test_unit_input_is_kept_bit_exact_and_zero_is_degenerate() -> None:
    unit = np.array([0.6, 0.8, 0.0])
    assert v.as_unit_vector3(unit, "a").tolist() == unit.tolist()
    with pytest.raises(DegenerateError, match="must be non-zero"):
        v.as_unit_vector3([0.0, 0.0, 1e-13], "a")
    with pytest.raises(DegenerateError, match="row 1 has zero length"):
        v.as_directions([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def test_weights() -> None:
    assert v.as_weights(None, 3).tolist() == [1.0, 1.0, 1.0]
    with pytest.raises(InvalidInputError, match="weights must be real numbers"):
        v.as_weights(np.ones(3) + 1j, 3)
    with pytest.raises(InvalidInputError, match="weights must have shape \\(3,\\)"):
        v.as_weights(np.ones(2), 3)
    with pytest.raises(InvalidInputError, match="weights must be finite and >= 0"):
        v.as_weights([1.0, -1.0, 1.0], 3)


@given(st.text(max_size=6) | st.booleans() | st.none() | st.complex_numbers())
def test_nothing_is_coerced_into_a_number(value) -> None:
    for check in (
        lambda x: v.as_finite(x, "x"), lambda x: v.as_count(x, "x"), lambda x: v.as_seed(x),
        lambda x: v.as_tolerance(x), lambda x: v.as_noise(x), lambda x: v.as_length(x, "x"),
    ):  # fmt: skip
        with pytest.raises(InvalidInputError):
            check(value)


def _study_accepts(**field) -> bool:
    try:
        StudyConfig(name="x", environments=("lab_tank",), strategies=("usd",), **field)
    except ConfigError:
        return False
    return True


def _accepts(check, value) -> bool:
    try:
        check(value)
    except InvalidInputError:
        return False
    return True


@pytest.mark.parametrize(
    ("field", "check", "values"),
    [
        ("tolerance", v.as_tolerance, [0.0, 1e-9, 0.5, 0.999, 1.0, 5.0, True, math.nan, "0.1"]),
        ("noises", v.as_noise, [0.0, 0.01, 0.05, 0.0500001, -1e-9, True, math.inf]),
        ("seed", v.as_seed, [0, 7, 2**70, -1, 1.5, True, None, "3"]),
        ("max_touches", lambda x: v.as_count(x, "n"), [1, 250, 0, -3, 2.0, True, "10"]),
        ("trials", lambda x: v.as_count(x, "n"), [1, 20, 0, 1.0, False]),
        ("max_path", lambda x: v.as_positive(x, "p"), [0.1, 60, 0, -1, math.nan, True]),
        ("eccentricities", v.ECCENTRICITY_RANGE.check, [0.0, 0.5, 0.99, 1.0, -0.1]),
        ("irregularities", v.IRREGULARITY_RANGE.check, [0.0, 0.1, 0.49, 0.5, -0.1]),
    ],
)  # fmt: skip
def test_the_ranges_are_study_config_ranges(field, check, values) -> None:
    for x in values:
        as_field = x if field not in ("noises", "eccentricities", "irregularities") else [x]
        checked = _accepts(lambda y: check(y, "x") if check in _RANGE_CHECKS else check(y), x)
        assert checked == _study_accepts(**{field: as_field}), (field, x)


_RANGE_CHECKS = (v.ECCENTRICITY_RANGE.check, v.IRREGULARITY_RANGE.check)
