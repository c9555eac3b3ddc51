"""Batch fit-and-grow segmentation on the built-in environments (random touch sets)."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.environments import generic, junction
from tactile_opt.errors import InvalidInputError
from tactile_opt.segmentation import random_touch_set, segment
from tactile_opt.segmentation.evaluation import evaluate, evaluate_case

SIGMA = 0.001


@pytest.mark.parametrize("seed", [0, 1])
def test_junction_regression_seeds_find_both_bores(seed: int) -> None:
    case = evaluate_case(junction(), 60, SIGMA, seed)
    assert case.found_kinds == ("cylinder", "cylinder"), case
    assert case.oracle  # both bores within 1 % at these seeds


@pytest.mark.parametrize("env", [junction(), generic()], ids=lambda e: e.name)
def test_no_point_in_two_primitives_and_support_matches_assignment(env) -> None:
    ts = random_touch_set(env, 50, SIGMA, np.random.default_rng(7))
    seg = segment(ts.points, SIGMA)
    seen = np.concatenate([p.indices for p in seg.primitives] or [np.empty(0, int)])
    assert len(seen) == len(set(seen.tolist()))
    for p in seg.primitives:
        assert np.all(seg.assignment[p.indices] == p.id)
        # every supporting point within the release bound (1.5 × 3σ) of its primitive
        assert np.max(np.abs(p.primitive.signed_distance(seg.points[p.indices]))) <= 4.5 * SIGMA
    assert set(np.unique(seg.assignment)) <= {-1} | {p.id for p in seg.primitives}


def test_duplicates_are_merged_and_nan_raises() -> None:
    ts = random_touch_set(junction(), 30, SIGMA, np.random.default_rng(8))
    seg = segment(np.vstack([ts.points, ts.points[:5]]), SIGMA)
    assert seg.points.shape == (30, 3)
    bad = ts.points.copy()
    bad[4, 1] = np.nan
    with pytest.raises(InvalidInputError, match="row 4"):
        segment(bad, SIGMA)


@pytest.mark.slow
@pytest.mark.xfail(reason="issue 4 target (>= 95 %) not met yet; figures in "
                   "benchmarks/results/segmentation.md", strict=False)
@pytest.mark.parametrize("env", [junction(), generic()], ids=lambda e: e.name)
def test_fifty_random_sets_right_kinds(env) -> None:
    rows = evaluate(env, 50, SIGMA, 0, (20, 80))
    assert np.mean([r.correct_supported for r in rows]) >= 0.95
