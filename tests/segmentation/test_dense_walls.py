"""Dense touch sets on every wall segment into exactly the walls: one primitive per wall.

The regression these guard against: sample-consensus seeds searched while no wall was mapped
yet took 8 touches of three walls (body, cap, top plate) as one chance cylinder, and a dense,
easy touch set fragmented into ten primitives.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from touch_cases import generic_walls

from tactile_opt.environments import Environment, generic, junction
from tactile_opt.segmentation import MapState, segment
from tactile_opt.segmentation.evaluation import grey_zone_correct, random_touch_set
from tactile_opt.segmentation.fit_and_grow import snapshot

SIGMA = 0.001
GENERIC, JUNCTION = generic(), junction()


def dense_touches(
    env: Environment, seed: int, lo: int = 20, hi: int = 40
) -> tuple[np.ndarray, np.ndarray]:
    """``lo``–``hi`` ray-cast touches on every wall of ``env``, in random order."""
    rng = np.random.default_rng(seed)
    for n in (400, 800, 1600, 3200):  # enough random touches that every wall has ``hi``
        ts = random_touch_set(env, n, SIGMA, rng)
        if all(np.count_nonzero(ts.labels == lab) >= hi for lab in env.ground_truth):
            break
    pick = []
    for lab in env.ground_truth:
        idx = np.flatnonzero(ts.labels == lab)
        k = int(rng.integers(lo, hi + 1))
        assert idx.size >= k, f"only {idx.size} touches on {lab}"
        pick.append(rng.choice(idx, size=k, replace=False))
    order = rng.permutation(np.concatenate(pick))
    return ts.points[order], ts.labels[order]


def one_per_wall(env: Environment, primitives: tuple, labels: np.ndarray) -> bool:
    kinds = {lab: p.kind for lab, p in env.ground_truth.items()}
    return len(primitives) == len(kinds) and grey_zone_correct(primitives, labels, kinds, 1)


def describe(primitives: tuple) -> list[tuple[str, int]]:
    return [(p.kind, p.n_points) for p in primitives]


def check_batch_one_per_wall(env: Environment, pts: np.ndarray, labels: np.ndarray) -> None:
    """Batch ``segment`` finds one primitive of the right kind per wall."""
    batch = segment(pts, SIGMA).primitives
    assert one_per_wall(env, batch, labels), describe(batch)


def check_one_per_wall(env: Environment, pts: np.ndarray, labels: np.ndarray) -> None:
    """Batch ``segment`` and ``MapState.add`` one touch at a time both find one primitive of
    the right kind per wall."""
    batch = segment(pts, SIGMA).primitives
    assert one_per_wall(env, batch, labels), describe(batch)
    m = MapState(SIGMA)
    for p in pts:  # one touch at a time, as the exploration loop adds them
        m.add(p)
    inc = snapshot(m).primitives
    assert one_per_wall(env, inc, labels), describe(inc)


SEEDS = st.integers(0, 2**32 - 1)


@settings(
    max_examples=2, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
@given(env=st.just(GENERIC), seed=SEEDS)
@example(env=GENERIC, seed=1423)  # a split cap the merge could not rejoin (merging._claimed)
def test_dense_touches_give_one_primitive_per_wall(env: Environment, seed: int) -> None:
    """Batch segmentation, fixed examples in the default suite (reproducible CI); the random
    search over many examples is the ``slow`` property below. The incremental map is checked on
    the regression sets and by :func:`test_dense_generic_sets_give_one_primitive_per_wall`."""
    check_batch_one_per_wall(env, *dense_touches(env, seed))


@pytest.mark.slow
def test_dense_generic_set_seed_0_is_not_fragmented_incrementally() -> None:
    """Seed 0 of the dense generic sets (20–40 touches per wall), one touch at a time: four
    primitives before the map was re-segmented at its support milestones (spheres of 38 and
    10, cylinders of 11 and 8, chance seeds mixing the body with the cap or the top plate)."""
    check_one_per_wall(GENERIC, *dense_touches(GENERIC, 0))


@pytest.mark.slow
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(env=st.just(GENERIC), seed=SEEDS)
def test_dense_touches_give_one_primitive_per_wall_many(env: Environment, seed: int) -> None:
    """Batch segmentation, many examples on the generic shape (the junction's known failure is
    the strict xfail below; a property over junction sets would fail on it about once in
    twelve)."""
    check_batch_one_per_wall(env, *dense_touches(env, seed))


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="known defect: 50 dense junction touches (seed 8) fragment into five 7–9-touch "
    "cylinders that each pass the chi-square test; seeds 0–7 and 9–11 "
    "give the two bores",
)
def test_dense_junction_set_known_fragmentation() -> None:
    pts, labels = dense_touches(JUNCTION, 8)
    assert one_per_wall(JUNCTION, segment(pts, SIGMA).primitives, labels)


@pytest.mark.slow
@pytest.mark.parametrize(
    "seed",
    [
        pytest.param(5276, marks=pytest.mark.xfail(
            strict=True,
            reason="known defect: a band of 10 body touches near the top plate is fitted as a "
            "sphere (r 0.123 m), 7 body touches stay unexplained and no cylinder is mapped "
            "(the 20 body touches alone fit one cylinder at chi2 11.5)")),
        pytest.param(4194303, marks=pytest.mark.xfail(
            strict=True,
            reason="known defect (a CI random example of 2026-12-22, also on 46d7c14): plane "
            "40, sphere 32, cylinder 29 and a second sphere of 9 touches")),
    ],
)
def test_dense_generic_set_known_failures(seed: int) -> None:
    """Dense generic sets that do not segment into the three walls (found by the random
    property above; 1 of the 400 sets 5060–5459 fails so)."""
    pts, labels = dense_touches(GENERIC, seed)
    assert one_per_wall(GENERIC, segment(pts, SIGMA).primitives, labels)


def test_a_sphere_piece_and_a_cylinder_piece_on_one_bore_become_a_cylinder() -> None:
    """Dense generic seed 2261 (found by a CI run of the slow property): a sphere piece and a
    cylinder piece on the body were replaced by a cone of half-angle 0.0046 rad, whose χ²
    drop over the cylinder on the same 26 points (9.9) is below the 1-parameter
    likelihood-ratio bound (10.8 at α = 10⁻³). Fails before the nested test of
    :mod:`tactile_opt.segmentation.replacement`."""
    pts, labels = dense_touches(GENERIC, 2261)
    batch = segment(pts, SIGMA).primitives
    assert one_per_wall(GENERIC, batch, labels), describe(batch)


# 5081: three cylinders (10, 10, 21 touches) before a union fit could release the touches
# another wall explains (merging._claimed)
@pytest.mark.parametrize("seed", [0, 3, 9, 5081])
def test_dense_junction_sets_give_both_bores(seed: int) -> None:
    pts, labels = dense_touches(JUNCTION, seed)
    batch = segment(pts, SIGMA).primitives
    assert one_per_wall(JUNCTION, batch, labels), describe(batch)


@pytest.mark.slow
def test_dense_generic_set_does_not_fragment() -> None:
    """Seed 0 of the regression: ten primitives (chance cylinders of 8–18 touches) before."""
    rng = np.random.default_rng(0)
    pts, _ = generic_walls(rng, SIGMA)
    n_cap = len(pts) - 90
    m = MapState(sigma=SIGMA)
    m.extend(pts)
    found = Counter(p.kind for p in m.primitives)
    assert found == Counter(["cylinder", "sphere", "plane"]), describe(m.primitives)
    sizes = {p.kind: p.n_points for p in m.primitives}
    # all but a few touches near the seams (body–cap, body–top) on their own wall
    assert sizes["cylinder"] >= 55 and sizes["plane"] >= 27 and sizes["sphere"] >= n_cap - 5


def generic_labels(pts: np.ndarray) -> np.ndarray:
    """The wall of each touch of :func:`touch_cases.generic_walls` (nearest of body, cap,
    top)."""
    r = np.hypot(pts[:, 0], pts[:, 1])
    d = np.column_stack([
        np.where((pts[:, 2] > 0) & (pts[:, 2] < 0.35), np.abs(r - 0.115), np.inf),
        np.where(pts[:, 2] <= 0, np.abs(np.linalg.norm(pts, axis=1) - 0.115), np.inf),
        np.where(r <= 0.1 + 5 * SIGMA, np.abs(pts[:, 2] - 0.35), np.inf),
    ])
    return np.array(["body", "cap", "top"])[np.argmin(d, axis=1)]


@pytest.mark.slow
@settings(max_examples=2, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=SEEDS)
def test_dense_generic_sets_give_one_primitive_per_wall(seed: int) -> None:
    pts, _ = generic_walls(np.random.default_rng(seed), SIGMA)
    check_one_per_wall(GENERIC, pts, generic_labels(pts))


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="known defect (a CI random example of 2026-12-22, also on 46d7c14): the batch "
    "gives plane 30, sphere 38, cylinder 51 and a second plane of 9 touches",
)
def test_dense_generic_walls_known_fragmentation() -> None:
    pts, _ = generic_walls(np.random.default_rng(807532), SIGMA)
    check_one_per_wall(GENERIC, pts, generic_labels(pts))


def test_small_mixed_cylinder_is_dropped_and_the_lateral_found() -> None:
    """junction, 34 touches (10 lateral, 24 main): a seed cylinder of 5 main-bore and 3
    lateral touches owned only 3 touches no other surface explains; once it is dissolved the
    main bore takes its touches back and the lateral seeds on its own 10."""
    rng = np.random.default_rng(3917595041)
    ts = random_touch_set(JUNCTION, 34, SIGMA, rng)
    seg = segment(ts.points, SIGMA)
    assert one_per_wall(JUNCTION, seg.primitives, ts.labels), describe(seg.primitives)


def test_a_sparse_lateral_of_nine_touches_is_kept() -> None:
    """The drop rule does not remove a true small cylinder: 9 lateral touches away from the
    main bore (more than 5 σ off its surface) stay a lateral cylinder."""
    rng = np.random.default_rng(7)
    ts = random_touch_set(JUNCTION, 400, SIGMA, rng)
    main = JUNCTION.ground_truth["main_bore"]
    lat = np.flatnonzero((ts.labels == "lateral_bore")
                         & (np.abs(main.signed_distance(ts.points)) > 5 * SIGMA))
    pick = np.concatenate([rng.choice(np.flatnonzero(ts.labels == "main_bore"), 30, False),
                           rng.choice(lat, 9, False)])
    pts, labels = ts.points[pick], ts.labels[pick]
    seg = segment(pts, SIGMA)
    assert one_per_wall(JUNCTION, seg.primitives, labels), describe(seg.primitives)
