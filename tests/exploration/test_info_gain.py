"""The info-gain objective's pieces, the strategy's runs, and determinism."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from touch_cases import bore_map, explored_generic

from tactile_opt.environments import generic
from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.exploration import InfoGainSearch, Outcome, View, explore
from tactile_opt.exploration.info_gain import _resample
from tactile_opt.exploration.information import (
    distance_gradients,
    empty_cone_angles,
    first_exits,
    information_gain,
)
from tactile_opt.geometry import Cylinder, Sphere
from tactile_opt.probing.touch import ProbeResult, Touch
from tactile_opt.segmentation import MapState

GENERIC = generic()
SIGMA = 1e-3


def _spd(rng: np.random.Generator, n: int, scale: float) -> np.ndarray:
    a = rng.normal(size=(n, n)) * scale
    return a @ a.T + np.eye(n) * scale**2 * 0.1


def test_d_gain_equals_the_log_det_decrease_computed_directly() -> None:
    rng = np.random.default_rng(0)
    cov = _spd(rng, 4, 2e-3)
    g = rng.normal(size=(5, 4))
    gain = information_gain(cov, g, SIGMA, "D")
    for gi, got in zip(g, gain, strict=True):
        post = np.linalg.inv(np.linalg.inv(cov) + np.outer(gi, gi) / SIGMA**2)
        direct = 0.5 * (np.linalg.slogdet(cov)[1] - np.linalg.slogdet(post)[1])
        assert got == pytest.approx(direct, rel=1e-9)


def test_a_gain_equals_the_relative_trace_decrease() -> None:
    rng = np.random.default_rng(1)
    cov = _spd(rng, 3, 1e-2)
    g = rng.normal(size=(4, 3))
    for gi, got in zip(g, information_gain(cov, g, SIGMA, "A"), strict=True):
        post = np.linalg.inv(np.linalg.inv(cov) + np.outer(gi, gi) / SIGMA**2)
        assert got == pytest.approx(1 - np.trace(post) / np.trace(cov), rel=1e-9)


def test_gain_on_an_overparameterised_covariance_is_the_minimal_one() -> None:
    # Σ_nat = G Σ_min Gᵀ (rank 4 of 7): the rank-one formula acts on the range
    rng = np.random.default_rng(2)
    cov_min = _spd(rng, 4, 1e-3)
    big = rng.normal(size=(7, 4))
    g_nat = rng.normal(size=(3, 7))
    got = information_gain(big @ cov_min @ big.T, g_nat, SIGMA)
    np.testing.assert_allclose(got, information_gain(cov_min, g_nat @ big, SIGMA), rtol=1e-9)


def test_distance_gradients_match_the_sphere_in_closed_form() -> None:
    s = Sphere([0.1, 0.0, 0.0], 0.2)
    x = np.array([[0.3, 0.0, 0.0], [0.1, 0.25, 0.0]])
    g = distance_gradients(s, x)
    u = (x - s.center) / np.linalg.norm(x - s.center, axis=1, keepdims=True)
    np.testing.assert_allclose(g[:, :3], -u, atol=1e-6)
    np.testing.assert_allclose(g[:, 3], -1.0, atol=1e-6)


def test_first_exits_finds_the_far_wall_of_a_bore() -> None:
    c = Cylinder([0, 0, 0], [0, 0, 1], 0.1)
    d = np.array([[1.0, 0, 0], [0, 0, 1.0]])
    t, which = first_exits([c], [-1.0], [0, 0, 0], d, np.array([1.0, 1.0]))
    assert t[0] == pytest.approx(0.1) and which[0] == 0
    assert which[1] == -1 and np.isinf(t[1])  # along the axis: no wall predicted


def _view(points: np.ndarray, position: np.ndarray) -> View:
    m = MapState(sigma=SIGMA)
    m.extend(points)
    return View(m, position, GENERIC.workspace, 0.01, lambda pid: False)


def test_an_unknown_direction_gets_the_exploration_bonus() -> None:
    pts = np.array([[0.1, 0.0, 0.0], [0.1, 0.02, 0.02], [0.1, -0.02, -0.02]])
    pos = np.array([0.0, 0.0, 0.0])
    assert GENERIC.workspace.contains(pos[None])[0]
    strat = InfoGainSearch(rng=np.random.default_rng(0))
    s = strat.score_lines(_view(pts, pos), np.array([[-1.0, 0, 0], [1.0, 0, 0]]))
    assert np.all(s["primitive"] == -1) and np.all(s["gain"] == 0)  # no primitive: unknown
    alpha = empty_cone_angles(pos, [[-1.0, 0, 0]], pts)[0]
    room = GENERIC.workspace.exit_distance(pos[None], np.array([[-1.0, 0, 0]]))[0]
    expected = alpha / np.pi * min(1.0, room / strat.max_unknown)
    assert s["explore"][0] == pytest.approx(expected)
    assert s["explore"][0] > 0.5 and s["explore"][1] < 0.01  # towards the touches: none
    assert s["score"][0] > s["score"][1]


def test_a_predicted_touch_on_an_unidentified_primitive_carries_its_gain() -> None:
    rng = np.random.default_rng(3)
    phi = rng.uniform(0, np.pi, 14)  # half the bore: the far half is informative
    z = rng.uniform(-0.05, 0.05, 14)
    pts = np.column_stack([0.115 * np.cos(phi), 0.115 * np.sin(phi), z])
    pts += rng.normal(0, SIGMA, pts.shape)
    view = _view(pts, np.array([0.0, 0.0, 0.0]))
    assert [p.kind for p in view.map.primitives] == ["cylinder"]
    strat = InfoGainSearch(rng=np.random.default_rng(0))
    s = strat.score_lines(view, np.array([[0.0, -1.0, 0.0]]))
    mp = view.map.primitives[0]
    x = s["t"][0] * np.array([[0.0, -1.0, 0.0]])
    expected = information_gain(mp.covariance, distance_gradients(mp.primitive, x), SIGMA)
    assert s["primitive"][0] == 0 and s["gain"][0] == pytest.approx(expected[0])
    assert s["gain"][0] > 0


def test_info_gain_runs_are_deterministic_and_touch_the_wall() -> None:
    a = explore(GENERIC, "info-gain", seed=3, max_touches=30)
    b = explore(GENERIC, "info-gain", seed=3, max_touches=30)
    np.testing.assert_array_equal(a.touch_points, b.touch_points)
    assert a.path_length == b.path_length
    assert np.all(np.abs(GENERIC.signed_distance(a.true_points)) < 1e-9)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"criterion": "E"}, InvalidInputError, "criterion must be one of D, A, C, got 'E'"),
        ({"weight": -1.0}, InvalidInputError, "option weight must be a number >= 0, got -1.0"),
        ({"n_directions": 3}, InvalidInputError, "n_directions must be an integer >= 6, got 3"),
        ({"novelty_power": 0.0}, InvalidInputError, "novelty_power"),
        ({"free_coverage": -0.1}, InvalidInputError, "free_coverage"),
    ],
)
def test_bad_options(kwargs: dict, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        InfoGainSearch(rng=np.random.default_rng(0), **kwargs)


def test_unknown_criterion_in_the_gain() -> None:
    with pytest.raises(UnknownNameError, match="unknown information criterion 'E'"):
        information_gain(np.eye(2), np.ones((1, 2)), SIGMA, "E")


# -- truth-free completeness ----------------------------------------------------------------


@pytest.mark.slow
def test_complete_needs_the_plate_that_closes_the_pipe() -> None:
    strat, view = explored_generic(SIGMA, with_top=True)
    assert sorted(p.kind for p in view.map.primitives) == ["cylinder", "plane", "sphere"]
    assert strat.unexplored(view).shape == (0, 3) and strat.uncovered(view).shape == (0, 3)
    assert strat.complete(view)
    # without the plate the map is confident about the cylinder and the cap, but claims free
    # space above the pipe where the tip has never been: not complete
    strat, view = explored_generic(SIGMA, with_top=False)
    assert sorted(p.kind for p in view.map.primitives) == ["cylinder", "sphere"]
    q = strat.unexplored(view)
    assert q.shape[0] > 0 and q[:, 2].max() > 0.35  # beyond the missing plate
    assert not strat.complete(view)


def test_touch_sides_follow_the_approach_not_the_visited_positions() -> None:
    # a cap touched from inside while the tip spends its time above it (outside the sphere)
    rng = np.random.default_rng(4)
    u = rng.normal(size=(20, 3))
    u[:, 2] = -np.abs(u[:, 2]) - 0.5
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    pts = 0.115 * u + rng.normal(0, SIGMA, (20, 3))
    m = MapState(sigma=SIGMA)
    m.extend(pts)
    assert [p.kind for p in m.primitives] == ["sphere"]
    strat = InfoGainSearch(rng=np.random.default_rng(0))
    strat.visited = [np.array([0.0, 0.0, 0.2 + 0.01 * k]) for k in range(5)]
    strat._free_at = {i: -u[i] for i in range(20)}
    view = View(m, strat.visited[-1], GENERIC.workspace, 0.01, lambda pid: False)
    assert strat.free_sides(view) == [1.0]
    assert strat.free_sides(view, from_touches=True) == [-1.0]


def test_an_unexplained_touch_off_every_surface_seeds_one_lattice() -> None:
    rng = np.random.default_rng(3)
    phi, z = rng.uniform(0, 2 * np.pi, 20), rng.uniform(-0.05, 0.05, 20)
    bore = np.column_stack([0.115 * np.cos(phi), 0.115 * np.sin(phi), z])
    stray = np.array([[0.0, 0.0, -0.11]])  # 11 cm below the bore's touches, on no surface
    m = MapState(sigma=SIGMA)
    m.extend(np.vstack([bore + rng.normal(0, SIGMA, bore.shape), stray]))
    assert m.assignment[-1] < 0
    strat = InfoGainSearch(rng=np.random.default_rng(0))
    strat._free_at = {20: np.array([0.0, 0.0, 1.0])}
    view = View(m, np.zeros(3), GENERIC.workspace, 0.01, lambda pid: False)
    assert strat.off_map(view, stray[0])
    strat.next_path(view)
    assert strat._last_kind == "usd"
    np.testing.assert_allclose(strat._pending_lattice.points[0], stray[0])
    strat.next_path(view)  # the same touch does not seed a second lattice
    assert strat._last_kind == "line"


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3), min_size=1, max_size=6),
    st.floats(0.005, 0.5),
)
def test_resampled_path_keeps_its_vertices_and_step(verts: list, step: float) -> None:
    path = np.asarray(verts, dtype=float)
    out = _resample(path, step)
    np.testing.assert_array_equal(out[0], path[0])
    np.testing.assert_allclose(out[-1], path[-1], atol=1e-12)
    assert np.all(np.linalg.norm(np.diff(out, axis=0), axis=1) <= step + 1e-12)
    for v in path:  # every vertex is a sample
        assert np.min(np.linalg.norm(out - v, axis=1)) < 1e-12


def test_free_space_already_travelled_is_worth_nothing_to_a_line() -> None:
    strat = InfoGainSearch(rng=np.random.default_rng(0))
    o = np.zeros(3)
    d = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    np.testing.assert_allclose(strat.unverified_length(o, d, np.array([0.3, 0.1])), [0.3, 0.1])
    # the tip travels 0.2 m down from the origin: that stretch is verified, the rest is not
    path = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -0.2]])
    res = ProbeResult("max_travel", None, path, 0.2, path[-1])
    strat.observe(Outcome([res], None), _view(np.empty((0, 3)), path[-1]))
    got = strat.unverified_length(o, d, np.array([0.3, 0.1]))
    # down: the samples beyond 0.2 m + free_coverage are fresh (to one sample spacing)
    assert got[0] == pytest.approx(0.3 - 0.2 - strat.free_coverage, abs=0.3 / 25 + 1e-12)
    # sideways: fresh beyond free_coverage from the start
    assert got[1] == pytest.approx(0.1 - strat.free_coverage, abs=0.1 / 25 + 1e-12)


def test_after_a_bump_the_next_line_backs_off_along_the_approach() -> None:
    m = bore_map(SIGMA)
    # the tip bumps the bore 1 cm from where it started, obliquely (45° up): the wall's cone
    # alone (80° about -x) would allow lines with an upward part, into that approach
    approach = np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0)
    hit = np.array([0.115, 0.0, 0.15])
    touch = Touch(hit, hit, approach, "body", np.array([1.0, 0.0, 0.0]), 0.0)
    tip = hit - [0.002, 0.0, 0.0]  # retracted from the wall
    view = View(m, tip, GENERIC.workspace, 0.01, lambda pid: False)
    update = m.add(hit)
    for length, bumped in ((0.01, True), (0.3, False)):
        res = ProbeResult("contact", touch, np.vstack([hit - length * approach, hit]), length, hit)
        strat = InfoGainSearch(rng=np.random.default_rng(0))
        strat.observe(Outcome([res], update), view)
        into = strat._directions(view) @ approach > 1e-12
        assert not np.any(into) if bumped else np.any(into)


def test_coverage_mode_heads_straight_for_a_flagged_place() -> None:
    rng = np.random.default_rng(6)
    phi, z = rng.uniform(0, 2 * np.pi, 20), rng.uniform(0.0, 0.1, 20)
    pts = np.column_stack([0.115 * np.cos(phi), 0.115 * np.sin(phi), z])
    m = MapState(sigma=SIGMA)
    m.extend(pts + rng.normal(0, SIGMA, pts.shape))
    pos = np.array([0.0, 0.0, 0.05])
    for known in (True, False):
        strat = InfoGainSearch(rng=np.random.default_rng(0), coverage_mode=True)
        path = np.array([[0.0, 0.0, -0.02], pos])
        res = ProbeResult("max_travel", None, path, 0.1, pos)
        view = View(m, pos, GENERIC.workspace, 0.01, lambda pid, k=known: k)
        strat.observe(Outcome([res], None), view)
        spots = np.vstack([strat.uncovered(view), strat.unexplored(view)])
        assert len(spots)  # the band of touches leaves the rest of the pipe flagged
        (line,) = strat.next_path(view)
        if known:  # every wall identified: straight to a flagged place (which: _best_spot)
            j = np.flatnonzero(np.all(spots == strat.last_scores["coverage"], axis=1))[0]
            v = spots[j] - pos
            np.testing.assert_allclose(line.direction, v / np.linalg.norm(v), atol=1e-12)
            assert line.max_travel == pytest.approx(np.linalg.norm(v) + strat.free_coverage)
        else:  # a wall to learn: the scored lines as usual
            assert "coverage" not in strat.last_scores
