"""Merging: one surface's regions merge, two walls' regions do not."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tactile_opt.fitting import fit
from tactile_opt.geometry import Cylinder, Plane, Sphere
from tactile_opt.segmentation import MapSettings
from tactile_opt.segmentation.merging import _claimed, merge_all, merge_candidates, try_merge
from tactile_opt.segmentation.regions import RegionSet

SIGMA = 0.001


def _two_regions(normal_b: list[float], seed: int = 0) -> RegionSet:
    """Region 0: 12 touches of the plane z = 0; region 1: 12 touches of a plane through the
    origin with ``normal_b``, 0.3 m away along x."""
    rng = np.random.default_rng(seed)
    a = Plane([0, 0, 0], [0, 0, 1]).sample(rng, 12, radius=0.1)
    b = Plane([0.3, 0, 0], normal_b).sample(rng, 12, radius=0.1)
    pts = np.vstack([a, b]) + rng.normal(0.0, SIGMA, (24, 3))
    rs = RegionSet(MapSettings(SIGMA))
    for p in pts:
        rs.append(p)
    for idx in (np.arange(12), np.arange(12, 24)):
        rs.new_region(idx, fit(pts[idx], "plane", sigma=SIGMA))
    return rs


def test_two_patches_of_one_plane_merge_under_the_older_id() -> None:
    rs = _two_regions([0, 0, 1])
    a, b = rs.regions[0], rs.regions[1]
    assert merge_candidates(rs, a, b)
    res, kept = try_merge(rs, a, b)
    assert res.kind == "plane" and len(kept) >= 22
    assert merge_all(rs)
    assert list(rs.regions) == [0] and np.all(rs.assign[:24][np.asarray(kept)] == 0)


def test_two_perpendicular_walls_do_not_merge() -> None:
    rs = _two_regions([1, 0, 0])
    a, b = rs.regions[0], rs.regions[1]
    assert not merge_candidates(rs, a, b)
    assert try_merge(rs, a, b) is None
    assert not merge_all(rs) and sorted(rs.regions) == [0, 1]


def _split_cap(seed: int, with_body_region: bool) -> RegionSet:
    """A generic shape's cap (sphere r 0.115 at the origin, lower hemisphere, 30 touches) held
    as two sphere regions that each took 3 touches of the body above it (z 0.05–0.3 m); with
    ``with_body_region`` the body's other 30 touches are a cylinder region too. The body
    touches pull each sphere fit off the cap (the dense generic set of seed 1423: spheres of
    0.130 and 0.150 m that one union fit could not explain)."""
    rng = np.random.default_rng(seed)
    cap = Sphere([0, 0, 0], 0.115).sample(rng, 30, direction=(0, 0, -1), cap_angle=np.pi / 2)
    body = Cylinder([0, 0, 0], [0, 0, 1], 0.115).sample(rng, 36, height_range=(0.05, 0.3))
    pts = np.vstack([cap, body]) + rng.normal(0.0, SIGMA, (66, 3))
    rs = RegionSet(MapSettings(SIGMA))
    for p in pts:
        rs.append(p)
    halves = (np.r_[0:15, 30:33], np.r_[15:30, 33:36])
    for idx in halves:
        rs.new_region(idx, fit(pts[idx], "sphere", sigma=SIGMA))
    if with_body_region:
        rs.new_region(np.arange(36, 66), fit(pts[36:], "cylinder", sigma=SIGMA))
    return rs


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_split_cap_merges_releasing_the_touches_another_wall_explains(seed: int) -> None:
    rs = _split_cap(seed, with_body_region=True)
    idx = np.asarray(rs.regions[0].indices + rs.regions[1].indices)
    # the property holds when the body's fit explains its 6 strays (each beyond its 3σ gate
    # with probability 0.27 %: then it is an outlier of the union like any other)
    assume(bool(np.all(_claimed(rs, idx, (0, 1))[idx >= 30])))
    merged = try_merge(rs, rs.regions[0], rs.regions[1])
    assert merged is not None
    res, kept = merged
    # what the union may release: any touch the body explains (the strays, and cap touches
    # near the seam), and of the others at most merge_release (10 %) of the union: the gate
    # releases a touch beyond 3σ, and a union fit that fails its χ² test keeps only the robust
    # inliers (seed 1419: 27 cap touches kept). A stray within the gate of the union may stay
    # (seed 3021 of 287 sets: one, the radius 4 mm off)
    released = ~np.isin(idx, kept)
    claimed = _claimed(rs, idx, (0, 1))
    assert np.count_nonzero(released & ~claimed) <= rs.settings.merge_release * idx.size
    assert np.count_nonzero(np.asarray(kept) >= 30) <= 1
    assert abs(res.primitive.radius - 0.115) < 5 * SIGMA


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_split_cap_does_not_merge_when_nothing_explains_the_rest(seed: int) -> None:
    """6 of 36 touches (17 %) off the union, more than ``merge_release`` (10 %), and no other
    wall to take them: the union is not one surface's."""
    rs = _split_cap(seed, with_body_region=False)
    assert try_merge(rs, rs.regions[0], rs.regions[1]) is None
