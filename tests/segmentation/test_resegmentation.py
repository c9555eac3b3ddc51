"""Re-segmentation: the description length, and a fragmented map replaced by the batch."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tactile_opt.fitting import fit
from tactile_opt.geometry import Plane
from tactile_opt.segmentation import MapSettings
from tactile_opt.segmentation.regions import RegionSet
from tactile_opt.segmentation.resegmentation import description_length, due, resegment

SIGMA = 0.001


def _plane_set(rng: np.random.Generator, n: int, parts: int) -> RegionSet:
    """``n`` noisy touches of one plane held by ``parts`` regions (a fragmented map)."""
    pts = Plane([0, 0, 0], [0, 0, 1]).sample(rng, n, radius=0.2)
    pts = pts + rng.normal(0.0, SIGMA, pts.shape)
    rs = RegionSet(MapSettings(SIGMA))
    for p in pts:
        rs.append(p)
    for idx in np.array_split(np.arange(n), parts):
        rs.new_region(idx, fit(pts[idx], "plane", sigma=SIGMA))
    return rs


def test_description_length_is_the_bic_in_chi_square_units() -> None:
    rs = _plane_set(np.random.default_rng(0), 30, 2)
    rs.assign[[3, 17]] = -1  # two unexplained points
    for r in rs.regions.values():
        r.indices = [i for i in r.indices if i not in (3, 17)]
    expected = 2 * 3.0**2
    for r in rs.regions.values():
        d = r.fit.primitive.signed_distance(rs.pts[r.indices])
        expected += float(d @ d) / SIGMA**2 + 3 * np.log(30)
    assert description_length(rs) == pytest.approx(expected)


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_fragmented_plane_is_replaced_by_one_plane(seed: int) -> None:
    """Four regions of one plane's 48 touches: the batch finds one plane, 9 parameters fewer
    (``9 ln 48 ≈ 35`` of description length against a χ² gain of about 9): it is adopted,
    under the id of the region it shares the most touches with."""
    rs = _plane_set(np.random.default_rng(seed), 48, 4)
    # the criterion keeps the fragments when their 9 extra parameters buy more χ² than
    # 9 ln 48 − resegment_evidence ≈ 25 (χ²₉ beyond that: p ≈ 0.002, seed 2222): such draws
    # favour the fragments by design and say nothing about re-segmentation
    one = fit(rs.points, "plane", sigma=SIGMA).primitive.signed_distance(rs.points)
    parts = sum(
        float(np.sum(r.fit.primitive.signed_distance(rs.pts[r.indices]) ** 2))
        for r in rs.regions.values()
    )
    gain = (float(one @ one) - parts) / SIGMA**2
    assume(gain < 9 * np.log(48) - rs.settings.resegment_evidence)
    old = set(rs.regions)
    assert resegment(rs)
    assert [r.fit.kind for r in rs.regions.values()] == ["plane"]
    (rid,) = rs.regions
    assert rid in old and len(rs.regions[rid].indices) >= 46  # a 3σ outlier or two may wait
    assert set(rs.assign[:48].tolist()) <= {rid, -1}


def test_one_region_is_never_re_segmented() -> None:
    rs = _plane_set(np.random.default_rng(1), 20, 1)
    assert not resegment(rs)


def test_a_map_is_checked_at_two_seed_sizes_then_each_doubling() -> None:
    rs = RegionSet(MapSettings(SIGMA))
    checks = []
    for i, p in enumerate(np.random.default_rng(2).normal(size=(70, 3))):
        rs.append(p)
        if due(rs):
            checks.append(i + 1)
    assert checks == [16, 32, 64]
