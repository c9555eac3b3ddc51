"""Merging: one surface's regions merge, two walls' regions do not."""

from __future__ import annotations

import numpy as np

from tactile_opt.fitting import fit
from tactile_opt.geometry import Plane
from tactile_opt.segmentation import MapSettings
from tactile_opt.segmentation.merging import merge_all, merge_candidates, try_merge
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
