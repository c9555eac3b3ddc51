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


@pytest.mark.parametrize(
    ("env", "n", "seed", "kinds"),
    [
        # sparse lateral bore: every 10-nearest group mixed both bores (sample consensus)
        (junction(), 33, 2471122328, ("cylinder", "cylinder")),
        (junction(), 29, 2613302452, ("cylinder", "cylinder")),
        # a cap of 8–11 touches seeded as a cylinder or swallowed by the body
        (generic(), 41, 927708477, ("cylinder", "sphere")),
        (generic(), 36, 673228719, ("cylinder", "sphere")),
        # a top plate whose rim touch the body cylinder also explains
        (generic(), 56, 2976135721, ("cylinder", "plane", "sphere")),
    ],
    ids=["junction-sparse-33", "junction-sparse-29", "generic-cap-41", "generic-cap-36",
         "generic-top-56"],
)
def test_regression_cases_of_earlier_rounds(env, n: int, seed: int, kinds) -> None:
    case = evaluate_case(env, n, SIGMA, seed)
    assert case.found_kinds == kinds, case
    assert case.correct_grey and case.shared == 0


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
@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("env", [junction(), generic()], ids=lambda e: e.name)
def test_fifty_random_sets_right_kinds(env, seed: int) -> None:
    """Issue 4's target: >= 95 % of 50 random sets get the right kinds (grey-zone criterion)
    at both seeds (it was 94 % at seed 0 when this was an expected failure; it passes since
    the kind registry's model choice and the replacement pass)."""
    rows = evaluate(env, 50, SIGMA, seed, (20, 80))
    assert sum(r.shared for r in rows) == 0
    assert np.mean([r.correct_grey for r in rows]) >= 0.95
