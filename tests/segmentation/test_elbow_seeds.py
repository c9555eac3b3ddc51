"""Seeding the bend between two legs (:mod:`tactile_opt.segmentation.elbow_seeds`)."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from joint_cases import elbow_triple

from tactile_opt.fitting import fit
from tactile_opt.geometry import Cylinder
from tactile_opt.segmentation import MapSettings
from tactile_opt.segmentation.elbow_seeds import elbow_seeds, tangent_bends
from tactile_opt.segmentation.regions import RegionSet

SIGMA = 1e-3


def _region_set(groups: list[np.ndarray], regions: list[int]) -> RegionSet:
    """All points of ``groups`` stored; the groups listed in ``regions`` made regions."""
    rs = RegionSet(MapSettings(SIGMA))
    start = 0
    for j, pts in enumerate(groups):
        for p in pts:
            rs.append(p)
        idx = np.arange(start, start + len(pts))
        if j in regions:
            rs.new_region(idx, fit(pts, "cylinder", sigma=SIGMA))
        start += len(pts)
    return rs


def test_the_family_holds_the_generating_bend() -> None:
    rng = np.random.default_rng(4)
    (c1, tor, c2), (p1, _, p2) = elbow_triple(rng, 20, 20, 0.0)
    x, bis, sin_h, _ = tangent_bends(c1, c2, p1, p2)
    centre = x + bis * tor.major_radius / sin_h
    assert np.linalg.norm(centre - tor.center) < 1e-9 * (1 + tor.major_radius)


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
@example(seed=175644)
@example(seed=129)  # legs' axes 7.2 mm apart, 0.25 m from their fitted points: the lever
def test_a_bend_between_two_legs_is_seeded(seed: int) -> None:
    """Legs mapped, the bend's 40 touches unexplained: the pass makes them a torus region of
    the bend's radius (within 4 of the fit's standard deviations: the noise sets them). A
    bend touch within 3 sigma of a leg's cylinder (next to a tangent seam) is the leg's as
    much as the bend's; of the others at least 90 % go to the torus (the CI random example
    seed 175644, a tight bend R/r = 1.7, gave 7 of 40 to the legs, each within 0.9 mm of a
    leg)."""
    rng = np.random.default_rng(seed)
    (c1, tor, c2), (p1, pt, p2) = elbow_triple(rng, 30, 40, SIGMA)
    rs = _region_set([p1, pt, p2], regions=[0, 2])
    assert elbow_seeds(rs)
    (torus,) = [r for r in rs.regions.values() if r.fit.kind == "torus"]
    near_leg = (np.abs(c1.signed_distance(pt)) <= 3 * SIGMA) | (
        np.abs(c2.signed_distance(pt)) <= 3 * SIGMA
    )
    clear = {len(p1) + i for i in np.flatnonzero(~near_leg)}
    assert len(clear & set(torus.indices)) >= 0.9 * len(clear)
    assert abs(torus.fit.primitive.major_radius - tor.major_radius) <= (
        4 * torus.fit.std["major_radius"] + 1e-9
    )
    assert not elbow_seeds(rs)  # the pair has its bend now


def test_a_mitred_joint_gets_no_bend() -> None:
    """Two pipes of one radius meeting at a sharp 45° mitre, every touch explained: no torus."""
    rng = np.random.default_rng(7)
    r = 0.12
    a = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], r)
    tilt = np.radians(45.0)
    b = Cylinder([0.0, 0.0, 0.0], [np.sin(tilt), 0.0, -np.cos(tilt)], r)
    pa = a.sample(rng, 40, height_range=(0.05, 0.4))
    pb = b.sample(rng, 40, height_range=(0.05 + r, 0.4))
    noisy = [p + SIGMA * rng.standard_normal(len(p))[:, None] * c.normal_at(p)
             for p, c in ((pa, a), (pb, b))]
    rs = _region_set(noisy, regions=[0, 1])
    assert not elbow_seeds(rs)
    assert all(reg.fit.kind == "cylinder" for reg in rs.regions.values())
