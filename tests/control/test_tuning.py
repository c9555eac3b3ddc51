"""Tuning: a quick L-BFGS run improves on the hand-chosen gains; registry errors."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from tactile_opt.control import default_log_gains, tune
from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.sim import ImpedanceGains


def test_quick_lbfgs_improves_on_defaults(problem):
    start = problem.value(default_log_gains())
    result = tune(problem, "lbfgs", budget=8, rng=np.random.default_rng(0))
    assert result.n_evaluations <= 8
    assert result.history[0] == pytest.approx(start, rel=1e-12)  # it starts at the defaults
    assert result.loss < 0.97 * start  # measured: about 12 % lower after 8 evaluations
    assert np.all(np.diff(result.best_history) <= 0)
    gains = result.gains
    assert isinstance(gains, ImpedanceGains)
    assert gains.stroke_stiffness == ImpedanceGains().stroke_stiffness


def test_search_baselines_respect_the_budget(problem):
    rs = tune(problem, "random", budget=3, rng=np.random.default_rng(0))
    grid = tune(problem, "grid", budget=4, rng=np.random.default_rng(0))
    assert rs.n_evaluations == 3 and grid.n_evaluations == 4
    assert rs.loss <= rs.history[0]


@pytest.mark.parametrize(
    ("method", "budget", "error", "message"),
    [
        ("adam", 3, UnknownNameError, "unknown tuning method 'adam'; valid: grid, lbfgs, random"),
        ("lbfgs", 0, InvalidInputError, "budget must be a positive int"),
    ],
)
def test_tune_rejects(problem, method, budget, error, message):
    with pytest.raises(error, match=message):
        tune(problem, method, budget=budget, rng=np.random.default_rng(0))


def test_control_public_names_exist():
    module = importlib.import_module("tactile_opt.control")
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing
