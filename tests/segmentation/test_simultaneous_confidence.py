"""The truth-free rule's intervals are simultaneous over every check of the map."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry import Cylinder, Plane
from tactile_opt.segmentation import (
    CONFIDENCE,
    confidence_quantiles,
    family_size,
    primitive_identification,
    segment,
    truth_free_status,
)

SIGMA = 1e-3
DRAWS = 40_000
#: Five binomial standard errors of a coverage estimated from DRAWS draws at 95 %.
COVERAGE_TOL = 5 * math.sqrt(CONFIDENCE * (1 - CONFIDENCE) / DRAWS)


def test_one_check_is_the_usual_95_percent() -> None:
    z, r = confidence_quantiles(0.95, 1)
    assert z == pytest.approx(1.959964, abs=1e-6)
    assert r**2 == pytest.approx(5.991465, abs=1e-6)  # χ²₂ 95 % quantile


@settings(max_examples=12, deadline=None)
@given(family=st.integers(1, 8), seed=st.integers(0, 2**32 - 1))
def test_the_family_covers_every_check_at_once(family: int, seed: int) -> None:
    z, r = confidence_quantiles(CONFIDENCE, family)
    rng = np.random.default_rng(seed)
    # half the checks one-dimensional, half plane normals (2-D): all must hold at once
    n2 = family // 2
    one = np.all(np.abs(rng.standard_normal((DRAWS, family - n2))) <= z, axis=1)
    two = np.all(np.sum(rng.standard_normal((DRAWS, n2, 2)) ** 2, axis=2) <= r**2, axis=1)
    assert np.mean(one & two) == pytest.approx(CONFIDENCE, abs=COVERAGE_TOL)


def test_quantiles_grow_with_the_family() -> None:
    q = [confidence_quantiles(0.95, m) for m in range(1, 6)]
    assert all(a[0] < b[0] and a[1] < b[1] for a, b in itertools.pairwise(q))


@pytest.mark.parametrize(("level", "family"), [(0.0, 1), (1.0, 1), (0.95, 0), (0.95, 1.5)])
def test_bad_levels_and_families_raise(level: float, family: float) -> None:
    with pytest.raises(InvalidInputError):
        confidence_quantiles(level, family)  # type: ignore[arg-type]


def _plane_strip() -> object:
    """A plane touched along a 30 × 2 cm strip: its normal is far less certain about the
    strip's long axis than across it."""
    rng = np.random.default_rng(5)
    xy = rng.uniform([-0.15, -0.01], [0.15, 0.01], (40, 2))
    pts = np.column_stack([xy, rng.normal(0, SIGMA, 40)])
    return segment(pts, SIGMA).primitives[0]


def test_a_plane_normal_uses_the_largest_axis_of_its_confidence_ellipse() -> None:
    mp = _plane_strip()
    assert mp.kind == "plane"
    ev = np.linalg.eigvalsh(mp.covariance[3:6, 3:6])
    assert ev[-1] > 50 * ev[-2]  # the strip: one direction dominates
    z, r = confidence_quantiles(CONFIDENCE, 1)
    cone = r * math.sqrt(ev[-1])
    st1 = primitive_identification(mp, 0.5, min_support=10)
    assert st1.half_widths["normal"] == pytest.approx(cone)
    # the former rule, 1.96 √tr Σ, is 20 % narrower on a strip: between the two, the plane
    # is not identified
    trace_rule = z * math.sqrt(np.sum(ev))
    assert trace_rule < 0.85 * cone
    assert not primitive_identification(mp, 0.5 * (trace_rule + cone), 10).identified
    assert primitive_identification(mp, 1.01 * cone, 10).identified


def test_a_map_checks_its_dimensions_together() -> None:
    rng = np.random.default_rng(11)
    bore = Cylinder([0, 0, 0], [0, 0, 1], 0.115)
    top = Plane([0, 0, 0.4], [0, 0, 1])
    pts = np.vstack([
        bore.sample(rng, 40, height_range=(-0.3, 0.3)),
        top.sample(rng, 40, radius=0.08),
    ])
    seg = segment(pts + rng.normal(0, SIGMA, pts.shape), SIGMA)
    assert sorted(seg.kinds) == ["cylinder", "plane"]
    assert family_size(seg.primitives) == 2
    cyl = next(p for p in seg.primitives if p.kind == "cylinder")
    status = truth_free_status(seg, 0.01).per_primitive[cyl.id]
    z2, _ = confidence_quantiles(CONFIDENCE, 2)
    assert status.half_widths["radius"] == pytest.approx(z2 * cyl.std["radius"])
    # a tolerance the cylinder meets alone but not together with the plate's check
    alone = primitive_identification(cyl, 0.01, seg.min_support).half_widths["radius"]
    tol = 0.5 * (alone + status.half_widths["radius"]) / cyl.primitive.radius
    assert primitive_identification(cyl, tol, seg.min_support).identified
    assert not truth_free_status(seg, tol).per_primitive[cyl.id].identified
