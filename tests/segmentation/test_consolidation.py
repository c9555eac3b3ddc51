"""Consolidation: the passes and their order."""

from __future__ import annotations

import numpy as np

from tactile_opt.geometry import Plane
from tactile_opt.segmentation import MapSettings
from tactile_opt.segmentation.consolidation import PASSES, consolidate, grow_all
from tactile_opt.segmentation.regions import RegionSet

SIGMA = 0.001


def test_the_passes_run_in_the_documented_order() -> None:
    assert [p.name for p in PASSES] == [
        "reassign", "tangent sides", "merge", "replace by larger", "hand over", "cede",
        "simplify",
        "re-choose duplicates", "re-seed", "consensus seeds", "elbow seeds", "drop unsupported",
    ]


def test_batch_growth_finds_a_plane_and_a_second_consolidation_changes_nothing() -> None:
    rng = np.random.default_rng(3)
    pts = Plane([0, 0, 0], [0, 0, 1]).sample(rng, 20) + rng.normal(0.0, SIGMA, (20, 3))
    rs = RegionSet(MapSettings(SIGMA))
    for p in pts:
        rs.append(p)
    grow_all(rs)
    assert [r.fit.kind for r in rs.regions.values()] == ["plane"]
    assert np.all(rs.assign[:20] >= 0)
    assert not consolidate(rs, full=True)  # a fixed point
