"""Truth-free and oracle identification status."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry import Cylinder, EllipticCylinder, Plane
from tactile_opt.segmentation import oracle_status, segment, truth_free_status

SIGMA = 0.001
TRUTH = Cylinder([0, 0, 0], [0, 0, 1], 0.115)


@pytest.fixture(scope="module")
def cylinder_map():
    rng = np.random.default_rng(11)
    pts = TRUTH.sample(rng, 40, height_range=(-0.3, 0.3))
    return segment(pts + rng.normal(0, SIGMA, pts.shape), SIGMA)


def test_well_sampled_cylinder_is_identified_both_ways(cylinder_map) -> None:
    assert cylinder_map.kinds == ("cylinder",)
    assert truth_free_status(cylinder_map, 0.01).identified
    o = oracle_status(cylinder_map, {"bore": TRUTH}, 0.01)
    assert o.identified and o.per_label["bore"][0] == cylinder_map.primitives[0].id


def test_oracle_rejects_a_wrong_radius_and_a_tilted_axis(cylinder_map) -> None:
    wrong = Cylinder([0, 0, 0], [0, 0, 1], 0.115 * 1.03)
    o = oracle_status(cylinder_map, {"bore": wrong}, 0.01)
    # the points lie 3.5 mm (3.5 σ) off the wrong wall: no match at all
    assert not o.identified and o.per_label["bore"][0] is None
    tilted = Cylinder([0, 0, 0], [np.sin(0.1), 0, np.cos(0.1)], 0.115)
    assert oracle_status(cylinder_map, {"bore": tilted}).per_label["bore"][0] is None


def test_oracle_needs_every_wall(cylinder_map) -> None:
    gt = {"bore": TRUTH, "top": Plane([0, 0, 1], [0, 0, 1])}
    o = oracle_status(cylinder_map, gt)
    assert not o.identified and o.per_label["top"] == (None, {})


def test_truth_free_tightens_with_tolerance(cylinder_map) -> None:
    st = truth_free_status(cylinder_map, 0.01).per_primitive[cylinder_map.primitives[0].id]
    rel = st.relative["radius"]
    assert truth_free_status(cylinder_map, 2 * rel).identified
    assert not truth_free_status(cylinder_map, rel / 2).identified


def test_few_points_are_not_supported() -> None:
    rng = np.random.default_rng(12)
    pts = Plane([0, 0, 0], [0, 0, 1]).sample(rng, 9)
    s = segment(pts + rng.normal(0, SIGMA, pts.shape), SIGMA, min_support=10)
    st = truth_free_status(s)
    assert not st.identified  # no supported primitive: not identified
    assert all(not p.supported for p in st.per_primitive.values())


def test_oracle_bad_input(cylinder_map) -> None:
    with pytest.raises(InvalidInputError, match="at least one ground-truth wall"):
        oracle_status(cylinder_map, {})
    with pytest.raises(InvalidInputError, match="tolerance must be finite and > 0"):
        oracle_status(cylinder_map, {"bore": TRUTH}, 0.0)


def test_truth_free_needs_the_seen_touches_covered() -> None:
    """A well-known bore plus a handful of touches on a wall not mapped yet (too few for a
    seed): the oracle says no (the wall is missing) and so must the truth-free rule."""
    rng = np.random.default_rng(11)
    bore = TRUTH.sample(rng, 40, height_range=(-0.3, 0.3))
    top = Plane([0, 0, 0.35], [0, 0, 1]).sample(rng, 5) * [0.05, 0.05, 1.0]
    pts = np.vstack([bore, top])
    seg = segment(pts + rng.normal(0, SIGMA, pts.shape), SIGMA)
    assert seg.kinds == ("cylinder",) and seg.outliers.size == 5
    assert not truth_free_status(seg, 0.01).identified
    gt = {"bore": TRUTH, "top": Plane([0, 0, 0.35], [0, 0, 1])}
    assert not oracle_status(seg, gt).identified


OVAL = EllipticCylinder.from_eccentricity([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.115, 0.5)


@pytest.fixture(scope="module")
def oval_map():
    """Touches all round an oval bore of eccentricity 0.5 (semi-axes 107 % and 93 %): the
    seeds are cylinder pieces, the replacement pass makes them one elliptic cylinder."""
    rng = np.random.default_rng(5)
    pts = OVAL.sample(rng, 70, height_range=(-0.2, 0.2))
    return segment(pts + rng.normal(0, SIGMA, (70, 1)) * OVAL.normal_at(pts), SIGMA)


def test_an_oval_bore_is_mapped_and_identified_as_an_elliptic_cylinder(oval_map) -> None:
    assert oval_map.kinds == ("elliptic_cylinder",)
    o = oracle_status(oval_map, {"bore": OVAL}, 0.01)
    assert o.identified and set(o.per_label["bore"][1]) == {"semi_major", "semi_minor"}
    a, b = OVAL.semi_major, OVAL.semi_minor
    for wrong in (EllipticCylinder([0, 0, 0], [0, 0, 1], [1, 0, 0], 1.02 * a, b),
                  EllipticCylinder([0, 0, 0], [0, 0, 1], [1, 0, 0], a, 0.98 * b)):
        assert not oracle_status(oval_map, {"bore": wrong}, 0.01).identified


def test_the_mean_radius_cylinder_stands_in_for_an_oval_bore(cylinder_map) -> None:
    """The paper's scoring: a cylinder of the mean radius identifies the oval bore whose
    mean circle it is (the points lie on the oval within the map's gate), not one 2 % larger."""
    oval = EllipticCylinder.from_eccentricity([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.115, 0.05)
    o = oracle_status(cylinder_map, {"bore": oval}, 0.01)
    assert o.identified and set(o.per_label["bore"][1]) == {"radius"}
    bigger = EllipticCylinder.from_eccentricity([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.1173, 0.05)
    assert not oracle_status(cylinder_map, {"bore": bigger}, 0.01).identified
