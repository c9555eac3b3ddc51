"""MapState: the incremental map contract, bad input, duplicates, outliers."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.geometry import Cylinder, Plane, Sphere
from tactile_opt.probing.touch import Touch
from tactile_opt.segmentation import MapState, MapUpdate

SIGMA = 0.001


def _noisy(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return points + rng.normal(0.0, SIGMA, points.shape)


def _plane_points(rng: np.random.Generator, n: int = 14) -> np.ndarray:
    pts = Plane([0, 0, 0], [0, 0, 1]).sample(rng, n)
    return _noisy(pts, rng)


def test_plane_touches_form_one_plane_with_stable_id() -> None:
    rng = np.random.default_rng(1)
    m = MapState(SIGMA)
    ups = [m.add(p) for p in _plane_points(rng, 16)]
    assert all(isinstance(u, MapUpdate) for u in ups)
    assert [p.kind for p in m.primitives] == ["plane"]
    pid = m.primitives[0].id
    born = next(i for i, u in enumerate(ups) if u.new_primitive)
    assert all(u.primitive_id == pid for u in ups[born + 1 :])
    assert all(u.known for u in ups[born + 1 :])  # explained by the plane that existed before
    assert not any(u.known for u in ups[:born])
    assert m.n_points == 16 and m.points.shape == (16, 3)
    assert np.all(m.assignment == pid)
    assert m.primitive_of_point(0).id == pid
    assert m.explains([0.01, 0.02, 0.0005]).id == pid
    assert m.explains([0.01, 0.02, 0.05]) is None  # 50 σ off the plane


def test_two_far_surfaces_give_two_primitives_and_disjoint_support() -> None:
    rng = np.random.default_rng(2)
    sphere = Sphere([0, 0, 0], 0.1).sample(rng, 20, cap_angle=1.2)
    cyl = Cylinder([1.0, 0, 0], [0, 0, 1], 0.115).sample(
        rng, 20, angle_range=(0, 2.0), height_range=(-0.15, 0.15)
    )
    pts = _noisy(np.vstack([sphere, cyl]), rng)
    order = rng.permutation(len(pts))
    m = MapState(SIGMA)
    m.extend(pts[order])
    kinds = sorted(p.kind for p in m.primitives)
    assert kinds == ["cylinder", "sphere"]
    seen = np.concatenate([p.indices for p in m.primitives])
    assert len(seen) == len(set(seen.tolist()))  # no point in two primitives
    for p in m.primitives:
        assert np.all(m.assignment[p.indices] == p.id)
    sph = next(p for p in m.primitives if p.kind == "sphere")
    # radius within 5 standard errors of the truth (1 mm noise, 20 touches)
    assert abs(sph.primitive.radius - 0.1) <= 5 * sph.std["radius"] + 1e-4


def test_far_point_stays_an_outlier() -> None:
    rng = np.random.default_rng(3)
    m = MapState(SIGMA)
    m.extend(_plane_points(rng))
    up = m.add([5.0, 5.0, 5.0])
    assert up.primitive_id is None and not up.known
    assert m.assignment[up.index] == -1
    assert m.primitive_of_point(up.index) is None


def test_duplicate_touch_is_merged() -> None:
    rng = np.random.default_rng(4)
    pts = _plane_points(rng)
    m = MapState(SIGMA)
    m.extend(pts)
    up = m.add(pts[3])
    assert up.duplicate and up.index == 3 and m.n_points == len(pts)


def test_touch_reads_only_the_measured_point() -> None:
    rng = np.random.default_rng(5)
    pts = _plane_points(rng)
    a, b = MapState(SIGMA), MapState(SIGMA)
    a.extend(pts)
    for p in pts:  # absurd ground truth: must be ignored
        b.add(Touch(p, p + 10.0, [0, 0, -1], "nowhere", [0, 0, -1]))
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.assignment, b.assignment)


def test_unknown_primitive_id_lists_valid_ids() -> None:
    m = MapState(SIGMA)
    m.extend(_plane_points(np.random.default_rng(6)))
    with pytest.raises(UnknownNameError, match="unknown primitive id 99; valid: 0"):
        m.primitive(99)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"sigma": float("nan")}, InvalidInputError, "MapState sigma must be finite and > 0"),
        ({"sigma": -1.0}, InvalidInputError, "MapState sigma must be finite and > 0"),
        ({"sigma": SIGMA, "kinds": ()}, InvalidInputError, "at least one primitive kind"),
        ({"sigma": SIGMA, "kinds": ("blob",)}, UnknownNameError, "unknown fit kind 'blob'"),
        ({"sigma": SIGMA, "seed_size": 2}, InvalidInputError, "seed_size must be an integer >= 4"),
        ({"sigma": SIGMA, "reach": 0.0}, InvalidInputError, "MapState reach must be finite"),
        ({"sigma": SIGMA, "min_support": 0}, InvalidInputError, "min_support must be a positive"),
        ({"sigma": SIGMA, "duplicate_distance": -1}, InvalidInputError, "duplicate_distance"),
    ],
)
def test_bad_settings(kwargs: dict, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        MapState(**kwargs)


@pytest.mark.parametrize(
    ("point", "match"),
    [
        ([np.nan, 0.0, 0.0], r"map point must be finite, got \[nan, 0.0, 0.0\]"),
        ([0.0, 0.0], r"map point must have shape \(3,\), got \(2,\)"),
        ("abc", "map point must be numeric"),
    ],
)
def test_bad_point(point: object, match: str) -> None:
    m = MapState(SIGMA)
    with pytest.raises(InvalidInputError, match=match):
        m.add(point)
    assert m.n_points == 0


def test_point_index_out_of_range() -> None:
    m = MapState(SIGMA)
    with pytest.raises(InvalidInputError, match="point index 0 out of range for a map of 0"):
        m.primitive_of_point(0)


@pytest.mark.slow
def test_same_seed_same_map() -> None:
    from tactile_opt.environments import junction
    from tactile_opt.segmentation import random_touch_set

    ts = random_touch_set(junction(), 30, SIGMA, np.random.default_rng(3))
    maps = [MapState(SIGMA, seed=4) for _ in range(2)]
    for m in maps:
        m.extend(ts.points)
    assert np.array_equal(maps[0].assignment, maps[1].assignment)
    assert [p.kind for p in maps[0].primitives] == [p.kind for p in maps[1].primitives]
