"""Shared solids and strategies for the geometry tests."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from tactile_opt.geometry import Cylinder, Plane, Sphere
from tactile_opt.geometry.csg import Solid, complement, intersection, leaf, union

#: Bore radii and slab of the paper's junction [m].
MAIN_RADIUS = 0.115
LATERAL_RADIUS = 0.09
LATERAL_TILT = np.deg2rad(5.0)
HALF_LENGTH = 1.0


def junction_solid() -> Solid:
    """Free space of a junction: two bores with intersecting axes, cut by a 2 m slab."""
    main = leaf(Cylinder([0, 0, 0], [0, 0, 1], MAIN_RADIUS), "main")
    lateral_axis = [np.sin(LATERAL_TILT), 0.0, np.cos(LATERAL_TILT)]
    lateral = leaf(Cylinder([0, 0, 0], lateral_axis, LATERAL_RADIUS), "lateral")
    bottom = leaf(Plane([0, 0, -HALF_LENGTH], [0, 0, -1]), "bottom")
    top = leaf(Plane([0, 0, HALF_LENGTH], [0, 0, 1]), "top")
    return intersection(union(main, lateral), bottom, top)


def generic_solid() -> Solid:
    """A cylinder capped by a tangent sphere and cut by a plane (smooth and sharp joins)."""
    r = 0.1
    cyl = leaf(Cylinder([0, 0, 0], [0, 0, 1], r), "cylinder")
    cap = leaf(Plane([0, 0, 0], [0, 0, 1]), "cap")
    sphere = leaf(Sphere([0, 0, 0], r), "sphere")
    cut = leaf(Plane([0, 0, 0.3], [0, 0.3, 1]), "cut")
    return intersection(union(intersection(cyl, complement(cap)), sphere), cut)


coords = st.floats(-0.3, 0.3, allow_nan=False, allow_infinity=False)
points3 = st.tuples(coords, coords, coords).map(np.array)
unit3 = (
    st.tuples(
        st.floats(-1, 1, allow_nan=False),
        st.floats(-1, 1, allow_nan=False),
        st.floats(-1, 1, allow_nan=False),
    )
    .filter(lambda v: float(np.linalg.norm(v)) > 0.1)
    .map(lambda v: np.array(v) / np.linalg.norm(v))
)
