"""Info-gain under the truth-free stop: its defaults there, the coverage line's choices, the
free space a wall blocked, and which walls stay wanted."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import generic
from tactile_opt.exploration import InfoGainSearch, Outcome, View, make_strategy
from tactile_opt.probing.touch import ProbeResult, Touch
from tactile_opt.segmentation import MapState

GENERIC = generic()
SIGMA = 1e-3


@pytest.mark.parametrize("truth_free", [False, True])
def test_truth_free_runs_take_the_strategys_truth_free_defaults(truth_free: bool) -> None:
    rng = np.random.default_rng(0)
    strat = make_strategy("info-gain", rng=rng, truth_free=truth_free)
    assert strat.coverage_mode is truth_free and not strat.verify_by_motion
    # an option given explicitly wins over the truth-free default
    off = make_strategy("info-gain", rng=rng, options={"coverage_mode": False}, truth_free=True)
    assert not off.coverage_mode
    # a strategy without truth-free defaults is built as without the flag
    cone = make_strategy("best-cone", rng=rng, truth_free=truth_free)
    assert cone.describe() == make_strategy("best-cone", rng=rng).describe()


def _band_of_touches(seed: int) -> tuple[InfoGainSearch, View]:
    """A band of touches round a pipe, every wall identified, the tip in the middle: the rest
    of the pipe is free space the map claims and the tip has not travelled."""
    rng = np.random.default_rng(seed)
    phi, z = rng.uniform(0, 2 * np.pi, 20), rng.uniform(0.0, 0.1, 20)
    pts = np.column_stack([0.115 * np.cos(phi), 0.115 * np.sin(phi), z])
    m = MapState(sigma=SIGMA)
    m.extend(pts + rng.normal(0, SIGMA, pts.shape))
    pos = np.array([0.0, 0.0, 0.05])
    # coverage 10 m: every predicted contact counts as touched, only free space is flagged
    strat = InfoGainSearch(
        rng=np.random.default_rng(seed), coverage_mode=True, coverage=10.0, sphere_coverage=1e3
    )
    res = ProbeResult("max_travel", None, np.array([[0.0, 0.0, -0.02], pos]), 0.07, pos)
    view = View(m, pos, GENERIC.workspace, 0.01, lambda pid: True)
    strat.observe(Outcome([res], None), view)
    return strat, view


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**16))
def test_free_space_a_wall_blocked_on_the_way_is_accounted_for(seed: int) -> None:
    strat, view = _band_of_touches(seed)
    assert strat.uncovered(view).shape == (0, 3)
    before = strat.unexplored(view)
    (line,) = strat.next_path(view)
    aim = strat._cover_aim
    assert aim is not None and len(before)
    v = aim - view.position
    np.testing.assert_allclose(line.direction, v / np.linalg.norm(v), atol=1e-12)
    # the line meets a wall on its way: the spot it went to verify is accounted for
    x = view.position + 0.03 * line.direction
    touch = Touch(point=x, true_point=x, approach=line.direction, label="w", normal=line.direction)
    hit = ProbeResult("contact", touch, np.array([view.position, x]), 0.03, x)
    strat.observe(Outcome([hit], None), view)
    after = strat.unexplored(view)
    assert len(after) < len(before)
    if len(after):
        assert np.min(np.linalg.norm(after - aim, axis=1)) > strat.free_coverage
    # every spot it dropped lay within free_coverage of the blocked one
    kept = {tuple(q) for q in after}
    dropped = np.array([q for q in before if tuple(q) not in kept])
    assert np.all(np.linalg.norm(dropped - aim, axis=1) <= strat.free_coverage + 1e-12)


def test_a_line_that_reaches_its_spot_blocks_nothing() -> None:
    strat, view = _band_of_touches(3)
    (line,) = strat.next_path(view)
    end = view.position + line.max_travel * line.direction
    res = ProbeResult("max_travel", None, np.array([view.position, end]), line.max_travel, end)
    strat.observe(Outcome([res], None), view)
    assert strat._blocked == []


@pytest.mark.parametrize(
    ("n_points", "converged", "identified", "wanted"),
    [
        (10, False, False, True),  # few touches: still worth learning, adequate or not
        (60, True, False, True),  # many touches, an adequate fit: its dimension is still noisy
        (60, False, False, False),  # many touches, the fit fails its chi-square: given up
        (60, True, True, False),  # identified: nothing left to learn
    ],
)
def test_past_max_usd_points_only_an_adequate_fit_stays_wanted(
    n_points: int, converged: bool, identified: bool, wanted: bool
) -> None:
    strat = InfoGainSearch(rng=np.random.default_rng(0), max_usd_points=40)
    mp = SimpleNamespace(id=7, n_points=n_points, fit=SimpleNamespace(converged=converged))
    view = View(MapState(sigma=SIGMA), np.zeros(3), GENERIC.workspace, 0.01, lambda p: identified)
    assert strat.wanted(view, mp) is wanted


def test_the_coverage_line_goes_where_it_settles_most_per_metre() -> None:
    strat = InfoGainSearch(rng=np.random.default_rng(0), coverage_mode=True)
    rng = np.random.default_rng(1)
    far = np.array([1.0, 0.0, 0.0]) + rng.uniform(-0.05, 0.05, (5, 3))  # five walls, together
    near = np.array([[0.0, 0.3, 0.0]])  # one wall, close by
    free = np.array([[0.0, 0.0, 0.3]]) + np.array([[0, 0, 0], [0, 0, 0.2], [0, 0, 0.4]])
    spots = np.vstack([far, near, free])  # walls first, then free space
    dist = np.linalg.norm(spots, axis=1)
    ok = np.ones(len(spots), dtype=bool)
    settled = np.array([5, 5, 5, 5, 5, 1, 1, 1, 1])  # free spots 0.2 m apart: each alone
    best = np.argmax(settled / (dist + strat.touch_cost))
    assert strat._best_spot(spots, 6, dist, ok) == best
    assert best < 5  # 5 walls / 1.15 m beat 1 wall / 0.4 m (touch_cost 0.1 m): not the nearest
    ok[:5] = False  # the cluster out of reach: the best of the rest
    rest = np.where(ok, settled / (dist + strat.touch_cost), -np.inf)
    assert strat._best_spot(spots, 6, dist, ok) == np.argmax(rest)


@settings(max_examples=25, deadline=None)
@given(
    radius=st.floats(0.02, 1.0),
    ratio=st.floats(0.05, 2.0),
    coverage=st.floats(0.01, 1.0),
)
def test_a_bore_is_covered_to_a_share_of_its_radius_when_asked(
    radius: float, ratio: float, coverage: float
) -> None:
    from tactile_opt.geometry import Cylinder, Plane, Torus

    z = np.array([0.0, 0.0, 1.0])
    pipe = Cylinder(np.zeros(3), z, radius)
    bend = Torus(np.zeros(3), z, 3.0 * radius, radius)
    plate = Plane(np.zeros(3), z)
    plain = InfoGainSearch(rng=np.random.default_rng(0), coverage=coverage)
    tight = InfoGainSearch(rng=np.random.default_rng(0), coverage=coverage, bore_coverage=ratio)
    for wall in (pipe, bend, plate):
        assert plain._covered_within(wall) == coverage  # 0: no cap
    expect = min(coverage, ratio * radius)
    assert tight._covered_within(pipe) == pytest.approx(expect)
    assert tight._covered_within(bend) == pytest.approx(expect)  # the tube's radius, not R
    assert tight._covered_within(plate) == coverage  # a plane has no radius
