"""Intersection curves: every sample lies on both surfaces; the expected number of curves."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import InvalidInputError
from tactile_opt.fitting import intersection_curves
from tactile_opt.geometry import Cone, Cylinder, Plane, Sphere

#: Closed-form roots: samples are on both surfaces to rounding of metre-scale coordinates.
ON_SURFACE = 1e-12

BORE = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.115)


def _on_both(curves, a, b) -> None:  # type: ignore[no-untyped-def]
    for c in curves:
        assert c.ndim == 2 and c.shape[1] == 3
        assert np.max(a.distance(c)) < ON_SURFACE
        assert np.max(b.distance(c)) < ON_SURFACE


@pytest.mark.parametrize(
    ("other", "count"),
    [
        (Plane([0, 0, 0.1], [0.3, 0.0, 1.0]), 1),  # tilted cut: one ellipse
        (Plane([0.05, 0, 0], [1.0, 0.0, 0.0]), 2),  # parallel to the axis: two lines
        (Plane([0.2, 0, 0], [1.0, 0.0, 0.0]), 0),  # misses
        (Sphere([0, 0, 0.3], 0.2), 2),  # centre on the axis: two circles
        (Sphere([0.1, 0, 0.3], 0.05), 1),  # pierces the wall: one loop
        (Cylinder([0, 0, 0.2], [1.0, 0.0, 0.0], 0.09), 2),  # smaller branch: two loops
        (Cylinder([0.3, 0, 0.2], [0.0, 1.0, 0.0], 0.09), 0),  # disjoint
        (Cylinder([0.02, 0, 0], [0.0, 0.0, 1.0], 0.09), 0),  # parallel axes
    ],
)
def test_curves_lie_on_both_surfaces(other, count) -> None:  # type: ignore[no-untyped-def]
    curves = intersection_curves(BORE, other, 200)
    assert len(curves) == count
    _on_both(curves, BORE, other)
    _on_both(intersection_curves(other, BORE, 200), BORE, other)  # either order


@settings(max_examples=20, deadline=None)
@given(
    r2=st.floats(0.05, 0.2),
    tilt=st.floats(0.2, 1.5),
    offset=st.floats(-0.05, 0.05),
)
def test_junction_curves_lie_on_both_cylinders(r2: float, tilt: float, offset: float) -> None:
    branch = Cylinder([offset, 0.0, 0.1], [np.cos(tilt), 0.1, np.sin(tilt)], r2)
    curves = intersection_curves(BORE, branch, 128)
    assert curves  # the axes meet (nearly), so the bores intersect
    _on_both(curves, BORE, branch)


def test_unsupported_pair_and_bad_n() -> None:
    cone = Cone([0, 0, 0], [0, 0, 1], 0.3)
    with pytest.raises(InvalidInputError, match="no intersection routine for cone-sphere; valid"):
        intersection_curves(cone, Sphere([0, 0, 0], 1.0))
    with pytest.raises(InvalidInputError, match="n must be >= 8 samples, got 3"):
        intersection_curves(BORE, BORE, 3)
