"""A short mapped run shared by the plotting tests: Best Cone in the laboratory junction to 2 %
(seed 0; two cylinders that meet, so the map has an intersection curve)."""

from __future__ import annotations

import pytest

from tactile_opt.environments import lab_tank
from tactile_opt.exploration import explore


@pytest.fixture(scope="session")
def lab_run():
    env = lab_tank()
    record = explore(env, "best-cone", seed=0, tolerance=0.02)
    assert record.identified and len(record.primitives) == 2
    return env, record
