"""The mapping loop: termination, determinism, records, stop rules, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tactile_opt.environments import generic, junction
from tactile_opt.errors import ConfigError, InvalidInputError, UnknownNameError
from tactile_opt.exploration import STRATEGIES, explore

GENERIC = generic()


@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_every_strategy_runs_and_records_consistently(name: str) -> None:
    rec = explore(GENERIC, name, seed=1, max_touches=40)
    assert rec.stop_reason in {"identified", "max_touches", "max_path", "max_motions", "stuck"}
    assert rec.n_touches <= 40
    assert rec.touch_points.shape == rec.true_points.shape == (rec.n_touches, 3)
    # measured touches are within a few sigma of the true ones; true ones lie on the wall
    assert np.all(np.linalg.norm(rec.touch_points - rec.true_points, axis=1) < 6e-3)
    assert np.all(np.abs(GENERIC.signed_distance(rec.true_points)) < 1e-9)
    # the recorded path is the travelled one
    seg = np.linalg.norm(np.diff(rec.path, axis=0), axis=1)
    assert seg.sum() <= rec.path_length + 1e-6
    assert rec.motion_time == pytest.approx(rec.path_length / 0.026)
    json.dumps(rec.to_dict())  # records serialise


def test_same_seed_same_run() -> None:
    a = explore(GENERIC, "best-cone", seed=5, max_touches=30)
    b = explore(GENERIC, "best-cone", seed=5, max_touches=30)
    np.testing.assert_array_equal(a.touch_points, b.touch_points)
    assert a.path_length == b.path_length
    c = explore(GENERIC, "best-cone", seed=6, max_touches=30)
    assert not np.array_equal(a.touch_points[:5], c.touch_points[:5])


@pytest.mark.slow
def test_best_cone_identifies_the_generic_shape() -> None:
    rec = explore(GENERIC, "best-cone", seed=2, max_touches=200)
    assert rec.identified and rec.oracle_identified
    kinds = sorted(p.kind for p in rec.primitives if p.matched_label)
    assert kinds == ["cylinder", "plane", "sphere"]


def test_confidence_stop_uses_no_ground_truth() -> None:
    rec = explore(junction(), "best-cone", seed=2, stop="confidence", max_touches=150)
    if rec.identified:
        assert rec.confidence_identified


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"strategy": "best_coen"}, UnknownNameError, "unknown strategy 'best_coen'; valid: "),
        ({"stop": "never"}, ConfigError, "unknown stop rule 'never'; valid: oracle, confidence"),
        ({"tolerance": 0.0}, InvalidInputError, r"tolerance must be a number in \(0, 1\), got 0"),
        ({"max_touches": 0}, InvalidInputError, "max_touches must be an integer >= 1, got 0"),
        ({"strategy_options": {"colour": 1}}, InvalidInputError, "has no option 'colour'"),
    ],
)
def test_bad_arguments(kwargs, error, message) -> None:
    with pytest.raises(error, match=message):
        explore(GENERIC, **kwargs)
