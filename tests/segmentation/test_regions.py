"""The region set: storage, duplicates, the adaptive reach, the gate."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.fitting import fit
from tactile_opt.geometry import Plane
from tactile_opt.segmentation import MapSettings
from tactile_opt.segmentation.regions import INITIAL_CAPACITY, RegionSet

SIGMA = 0.001


def test_points_are_stored_and_duplicates_found() -> None:
    rs = RegionSet(MapSettings(SIGMA, duplicate_distance=1e-4))
    pts = np.random.default_rng(0).normal(size=(INITIAL_CAPACITY + 5, 3))
    assert [rs.append(p) for p in pts] == list(range(len(pts)))  # past the first capacity
    np.testing.assert_array_equal(rs.points, pts)
    assert rs.duplicate_of(pts[3] + 5e-5) == 3 and rs.duplicate_of(pts[3] + 1e-3) is None
    np.testing.assert_array_equal(rs.unexplained(), np.arange(len(pts)))


def test_adaptive_reach_follows_the_spacing() -> None:
    rs = RegionSet(MapSettings(SIGMA))
    assert rs.reach == pytest.approx(0.1)  # no points: the smallest reach
    for x in np.arange(10) * 0.2:  # touches 0.2 m apart: 3 × 0.2 m
        rs.append(np.array([x, 0.0, 0.0]))
    assert rs.reach == pytest.approx(0.6)
    assert RegionSet(MapSettings(SIGMA, reach=0.25)).reach == 0.25


def test_the_gate_needs_the_surface_and_the_support() -> None:
    rng = np.random.default_rng(1)
    pts = Plane([0, 0, 0], [0, 0, 1]).sample(rng, 20, radius=0.1)
    pts = pts + rng.normal(0.0, SIGMA, pts.shape)
    rs = RegionSet(MapSettings(SIGMA))
    for p in pts:
        rs.append(p)
    rid = rs.new_region(np.arange(20), fit(pts, "plane", sigma=SIGMA))
    queries = np.array([
        [0.02, 0.01, 0.0],  # on the plane, among its touches
        [0.02, 0.01, 0.01],  # 10 σ off the plane
        [0.9, 0.0, 0.0],  # on the plane but far beyond the support
    ])
    ok, near = rs.gated(rs.regions[rid], queries, rs.reach)
    assert ok.tolist() == [True, False, False] and near[2] > 0.7
    assert rs.best_region(queries[0]) == rid and rs.best_region(queries[1]) is None


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_cylinder_region_on_an_oval_bore_becomes_an_elliptic_cylinder(seed: int) -> None:
    """A region fitted as a cylinder to 60 touches spread round an oval bore (semi-axes 0.125
    / 0.118 m, 6 % ovality, 1 mm noise): no kind of the map's own explains them all (the
    cylinder only by releasing those at the ends of the axes), so at its next model choice
    the region takes the elliptic cylinder, which does, with both semi-axes within 2 mm.
    Before, it stayed a cylinder that fails its chi-square test until the replacement pass
    found a *pair* of pieces, which a single region never is."""
    rng = np.random.default_rng(seed)
    n = 60
    th = rng.uniform(0.0, 2.0 * np.pi, n)
    z = rng.uniform(-0.3, 0.3, n)
    pts = np.column_stack([0.125 * np.cos(th), 0.118 * np.sin(th), z])
    pts = pts + rng.normal(0.0, SIGMA, pts.shape)
    rs = RegionSet(MapSettings(SIGMA))
    for p in pts:
        rs.append(p)
    rid = rs.new_region(np.arange(n), fit(pts, "cylinder", sigma=SIGMA))
    region = rs.regions[rid]
    region.selected_at = 1  # a new model choice is due
    rs.refit(region)
    assert region.fit.kind == "elliptic_cylinder", region.fit.kind
    dims = region.fit.primitive.dimensions()
    assert abs(dims["semi_major"] - 0.125) < 0.002 and abs(dims["semi_minor"] - 0.118) < 0.002
    assert len(region.indices) == n  # nothing released
