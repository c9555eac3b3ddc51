"""Info-gain: bores that meet are joined by a union; a missed prediction leaves a hole."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from touch_cases import bore_map

from tactile_opt.environments import generic
from tactile_opt.exploration import InfoGainSearch, Line, Outcome, View
from tactile_opt.geometry import Cylinder, Plane
from tactile_opt.probing.touch import ProbeResult, Touch
from tactile_opt.segmentation.relations import RelationLink

SIGMA = 1e-3
GENERIC = generic()
ALPHA = np.deg2rad(5.0)
MAIN = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.115)
LATERAL = Cylinder([0.0, 0.0, 0.0], [np.sin(ALPHA), 0.0, -np.cos(ALPHA)], 0.09)
MARGIN = 0.005  # the default union_margin


def _ring(cyl: Cylinder, theta: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Points of a (near-vertical) cylinder at angles ``theta`` round its axis, heights ``z``."""
    c = cyl.point + cyl.axis * (z / cyl.axis[2])[:, None]  # axis point at height z
    radial = np.column_stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)])
    radial -= (radial @ cyl.axis)[:, None] * cyl.axis
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    return c + cyl.radius * radial


def _main_touches(n: int, n_deep: int) -> np.ndarray:
    """``n`` touches of the main bore at z ≈ -1 m, ``n_deep`` of them in the lateral's rock
    side (x < 0, far from it), the others in its free side (x ≈ 0.115, inside it)."""
    z = np.linspace(-1.1, -0.9, n)
    theta = np.where(np.arange(n) < n_deep, np.pi + np.linspace(-1, 1, n), 0.0)
    return _ring(MAIN, theta, z)


def _lateral_touches(n: int, n_deep: int) -> np.ndarray:
    """``n`` touches of the lateral bore, ``n_deep`` outside the main bore (x ≈ 0.18), the
    others inside it (x ≈ 0)."""
    z = np.linspace(-1.1, -0.9, n)
    theta = np.where(np.arange(n) < n_deep, np.linspace(-0.5, 0.5, n), np.pi)
    return _ring(LATERAL, theta, z)


def _fake_view(groups: list[tuple[int, object, np.ndarray]], relations=None) -> View:
    """A view of a minimal map: ``(id, primitive, touches)`` per primitive."""
    pts, prims, start = [], [], 0
    for k, (pid, prim, p) in enumerate(groups):
        idx = tuple(range(start, start + len(p)))
        start += len(p)
        pts.append(p)
        rel = () if relations is None else relations[k]
        prims.append(SimpleNamespace(id=pid, primitive=prim, indices=idx, n_points=len(p),
                                     relations=rel))
    fake = SimpleNamespace(primitives=tuple(prims), points=np.vstack(pts))
    return View(fake, np.array([-0.05, 0.0, -1.0]), GENERIC.workspace, 0.01, lambda pid: False)


def _strat(**kw) -> InfoGainSearch:
    return InfoGainSearch(rng=np.random.default_rng(0), **kw)


def test_the_touch_geometry_is_what_the_tests_say() -> None:
    m = _main_touches(12, 5)
    lat = _lateral_touches(12, 5)
    assert np.all(np.abs(MAIN.signed_distance(m)) < 1e-12)
    assert np.all(np.abs(LATERAL.signed_distance(lat)) < 1e-12)
    # deep = in the other's rock side (outside its cylinder) by more than the margin
    np.testing.assert_array_equal(LATERAL.signed_distance(m) > MARGIN, np.arange(12) < 5)
    np.testing.assert_array_equal(MAIN.signed_distance(lat) > MARGIN, np.arange(12) < 5)


def test_two_bores_that_meet_are_joined() -> None:
    view = _fake_view([(3, MAIN, _main_touches(12, 12)), (7, LATERAL, _lateral_touches(10, 10))])
    assert _strat().unions(view, [-1.0, -1.0]) == [[1], [0]]
    assert _strat(union_margin=0.0).unions(view, [-1.0, -1.0]) == [[], []]
    # free sides the other way round (both outside): every touch is on the other's free side
    assert _strat().unions(view, [1.0, 1.0]) == [[], []]


@pytest.mark.parametrize(
    ("n_main", "deep_main", "n_lat", "deep_lat", "joined"),
    [
        (12, 12, 4, 3, True),  # 3 of 4: at least 3 and 25 %
        (12, 12, 4, 2, False),  # 2 of 4: fewer than 3
        (12, 2, 4, 4, False),  # the main's side too: 2 of 12
        (12, 3, 4, 4, True),
        (20, 20, 20, 5, True),  # 5 of 20 = 25 %
        (20, 20, 20, 4, False),  # 4 of 20 < 25 % although >= 3
        (20, 4, 20, 20, False),
    ],
)
def test_each_needs_three_and_a_quarter_of_its_touches_in_the_other_rock(
    n_main: int, deep_main: int, n_lat: int, deep_lat: int, joined: bool
) -> None:
    view = _fake_view([(0, MAIN, _main_touches(n_main, deep_main)),
                       (1, LATERAL, _lateral_touches(n_lat, deep_lat))])
    assert _strat().unions(view, [-1.0, -1.0]) == ([[1], [0]] if joined else [[], []])


def test_a_plate_across_the_bore_is_never_joined() -> None:
    # a plate closing the main bore at z = -0.5 (free below): its touches are inside the bore
    rng = np.random.default_rng(0)
    rho, phi = 0.1 * np.sqrt(rng.uniform(size=12)), rng.uniform(0, 2 * np.pi, 12)
    plate = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), np.full(12, -0.5)])
    view = _fake_view([(0, MAIN, _main_touches(12, 12)),
                       (1, Plane([0.0, 0.0, -0.5], [0.0, 0.0, 1.0]), plate)])
    assert _strat().unions(view, [-1.0, -1.0]) == [[], []]


@pytest.mark.parametrize("which", [0, 1])
def test_a_tangency_relation_prevents_the_union(which: int) -> None:
    groups = [(3, MAIN, _main_touches(12, 12)), (7, LATERAL, _lateral_touches(10, 10))]
    other = 7 if which == 0 else 3
    relations = [(), ()]
    relations[which] = (RelationLink("sphere-tangent-cylinder", other),)
    assert _strat().unions(_fake_view(groups, relations), [-1.0, -1.0]) == [[], []]
    # a relation to a third primitive, or not a tangency, does not
    relations[which] = (RelationLink("sphere-tangent-cylinder", 99),)
    assert _strat().unions(_fake_view(groups, relations), [-1.0, -1.0]) == [[1], [0]]
    relations[which] = (RelationLink("coaxial-cylinders", other),)
    assert _strat().unions(_fake_view(groups, relations), [-1.0, -1.0]) == [[1], [0]]


# -- missed predictions ----------------------------------------------------------------------


def _bore_view() -> View:
    m = bore_map(SIGMA)
    assert [p.kind for p in m.primitives] == ["cylinder"]
    return View(m, np.array([0.0, 0.0, 0.05]), GENERIC.workspace, 0.01, lambda pid: False)


def _aimed_line(strat: InfoGainSearch, view: View) -> tuple[Line, np.ndarray]:
    """The strategy's next line (no exploration bonus: it aims at the bore) and its aim."""
    (line,) = strat.next_path(view)
    s = strat.last_scores
    assert s["primitive"] == 0 and s["gain"] > 0
    aim = view.position + s["t"] * np.asarray(line.direction)
    assert abs(float(view.map.primitives[0].primitive.signed_distance(aim[None])[0])) < 1e-9
    return line, aim


def _result(view: View, line: Line, end: np.ndarray, touched: bool) -> ProbeResult:
    path = np.vstack([view.position, end])
    length = float(np.linalg.norm(end - view.position))
    if not touched:
        return ProbeResult("max_travel", None, path, length, end)
    touch = Touch(end, end, np.asarray(line.direction), "bore", np.asarray(line.direction))
    return ProbeResult("contact", touch, path, length, end)


def test_a_line_that_touches_nothing_where_predicted_leaves_a_hole_there() -> None:
    view = _bore_view()
    strat = _strat(weight=0.0)
    assert strat.holes(view) == [None]
    line, aim = _aimed_line(strat, view)
    end = view.position + 0.3 * np.asarray(line.direction)  # the tip went through
    strat.observe(Outcome([_result(view, line, end, touched=False)], None), view)
    (tree,) = strat.holes(view)
    np.testing.assert_allclose(tree.data, aim[None])
    # the same line is no longer predicted to touch the bore
    s = strat.score_lines(view, np.asarray(line.direction)[None])
    assert s["primitive"][0] == -1


@pytest.mark.parametrize(("offset", "miss"), [(0.0, False), (2 * SIGMA, False), (0.02, True)])
def test_a_contact_on_the_aimed_surface_is_no_miss_one_off_it_is(offset: float, miss: bool) -> None:
    view = _bore_view()
    strat = _strat(weight=0.0)
    line, aim = _aimed_line(strat, view)
    end = aim - offset * np.asarray(line.direction)  # short of the predicted wall
    strat.observe(Outcome([_result(view, line, end, touched=True)], None), view)
    (tree,) = strat.holes(view)
    if miss:
        np.testing.assert_allclose(tree.data, aim[None])
    else:
        assert tree is None


def test_without_a_miss_radius_nothing_is_recorded() -> None:
    view = _bore_view()
    strat = _strat(weight=0.0, miss_radius=0.0)
    (line,) = strat.next_path(view)
    end = view.position + 0.3 * np.asarray(line.direction)
    strat.observe(Outcome([_result(view, line, end, touched=False)], None), view)
    assert strat.holes(view) == [None]


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("complete_trims", "holes"),
        ("miss_radius", -0.01),
        ("union_margin", float("nan")),
        ("arc_lead", 1.6),
    ],
)
def test_bad_trim_options_raise(option: str, value: object) -> None:
    from tactile_opt.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match=option):
        InfoGainSearch(rng=np.random.default_rng(0), **{option: value})


def test_the_completeness_test_uses_unions_but_not_misses_by_default() -> None:
    s = InfoGainSearch(rng=np.random.default_rng(0))
    assert s.complete_trims == "unions"
    assert s.describe()["lattice_on_unknown"] is True


def test_a_touch_overrules_the_union_next_to_it() -> None:
    """A tee: the run (axis z) and a branch (axis x, open towards +x only); the branch's
    infinite cylinder reaches through the run's far wall at x = −0.115, where the union voids
    the run. Where the tip has touched that wall, the run is predicted there again; elsewhere
    in the branch's free side it stays void."""
    from scipy.spatial import cKDTree

    from tactile_opt.exploration.information import first_exits

    run = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.115)
    branch = Cylinder([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.1)
    dirs = np.array([[-1.0, 0.0, 0.0], [-np.cos(0.3), np.sin(0.3), 0.0]])
    room = np.full(2, 0.2)  # short of the branch's own wall (0.34 m along the tilted ray)
    kw = {"unions": [[1], [0]], "union_margin": MARGIN}
    t, which = first_exits([run, branch], [-1.0, -1.0], np.zeros(3), dirs, room, **kw)
    np.testing.assert_array_equal(which, -1)  # voided by the union
    touched = [cKDTree(np.array([[-0.115, 0.0, 0.0]])), None]
    t, which = first_exits([run, branch], [-1.0, -1.0], np.zeros(3), dirs, room, **kw,
                           touched=touched, touched_radius=0.02)
    # the touched spot is a wall again; 0.3 rad round the bore (34 mm away) it is not
    np.testing.assert_array_equal(which, [0, -1])
    assert abs(t[0] - 0.115) < 1e-12
