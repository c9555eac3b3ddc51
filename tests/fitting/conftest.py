"""Fixtures of the fitting tests (the data generators are in ``fitting_cases``)."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20090101)
