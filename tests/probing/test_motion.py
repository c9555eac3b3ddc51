"""The motion-time model."""

from __future__ import annotations

import pytest

from tactile_opt.errors import InvalidInputError
from tactile_opt.probing.motion import MotionTimeModel


def test_default_reproduces_the_papers_usd_row() -> None:
    # Table I, USD: 8.1 m in 311 s
    assert MotionTimeModel().time(8.1, 68) == pytest.approx(311.0, rel=0.01)


def test_dwell_adds_per_touch() -> None:
    m = MotionTimeModel(speed=0.05, dwell=1.5)
    assert m.time(1.0, 4) == pytest.approx(20.0 + 6.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"speed": 0.0}, "speed must be finite and > 0"),
        ({"speed": float("nan")}, "speed must be finite and > 0"),
        ({"dwell": -1.0}, "dwell must be finite and >= 0"),
        ({"dwell": float("nan")}, "dwell must be finite and >= 0"),
    ],
)
def test_bad_model(kwargs, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        MotionTimeModel(**kwargs)
