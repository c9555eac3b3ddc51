"""Shared solids and strategies for the geometry tests."""

from __future__ import annotations

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

from tactile_opt.geometry import Cone, Cylinder, Plane, Sphere, Torus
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


def examples(n: int) -> int:
    """``n`` examples under the default profile (40), scaled with the loaded profile's
    ``max_examples`` (12x under ``HYPOTHESIS_PROFILE=thorough``)."""
    return n * max(1, settings.default.max_examples // 40)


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


# -- unions of pieces cut on shared planes -------------------------------------------------
def _plane_through(point, normal, rng, spread=0.3) -> Plane:
    """The plane through ``point`` with ``normal``, represented by another of its points (so
    that two pieces sharing it round differently)."""
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    shift = rng.normal(size=3) * spread
    return Plane(np.asarray(point) + shift - (shift @ n) * n, n)


def split_cylinder(rng: np.random.Generator) -> tuple[Solid, set[str], np.ndarray]:
    """An infinite cylinder as a union of pieces cut by 1-3 oblique shared planes.

    Returns the solid, the labels of the cut planes (never a wall of the union) and points
    inside it (N, 3)."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    base = rng.uniform(-0.2, 0.2, 3)
    radius = rng.uniform(0.05, 0.2)
    cyl = Cylinder(base, axis, radius)
    cuts = np.sort(rng.uniform(-0.4, 0.4, rng.integers(1, 4)))
    normals = [axis + 0.4 * rng.normal(size=3) for _ in cuts]
    pieces, labels = [], set()
    for k in range(len(cuts) + 1):
        parts = [leaf(cyl, f"wall{k}")]
        if k > 0:  # above cut k-1
            below = _plane_through(base + cuts[k - 1] * axis, -normals[k - 1], rng)
            parts.append(leaf(below, f"lo{k}"))
            labels.add(f"lo{k}")
        if k < len(cuts):  # below cut k
            above = _plane_through(base + cuts[k] * axis, normals[k], rng)
            parts.append(leaf(above, f"hi{k}"))
            labels.add(f"hi{k}")
        pieces.append(intersection(*parts))
    inside = _disk_points(rng, base, axis, 0.95 * radius, -0.5, 0.5)
    return union(*pieces), labels, inside


def split_cone(rng: np.random.Generator) -> tuple[Solid, set[str], np.ndarray]:
    """A cone section as a union of 2-4 pieces cut by planes perpendicular to its axis."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    apex = rng.uniform(-0.3, 0.3, 3)
    alpha = rng.uniform(np.radians(5), np.radians(40))
    cone = Cone(apex, axis, alpha)
    heights = np.sort(rng.uniform(0.1, 0.6, rng.integers(3, 6)))
    pieces, labels = [], set()
    for k in range(len(heights) - 1):
        lo_p = _plane_through(apex + heights[k] * axis, -axis, rng)
        hi_p = _plane_through(apex + heights[k + 1] * axis, axis, rng)
        lo_l = "bottom" if k == 0 else f"lo{k}"
        hi_l = "top" if k == len(heights) - 2 else f"hi{k}"
        labels |= {lo_l, hi_l} - {"bottom", "top"}
        pieces.append(intersection(leaf(cone, f"wall{k}"), leaf(lo_p, lo_l), leaf(hi_p, hi_l)))
    h = rng.uniform(heights[0], heights[-1], 64)
    rho = 0.9 * h * np.tan(alpha) * np.sqrt(rng.uniform(0, 1, 64))
    inside = _around(rng, apex + h[:, None] * axis, axis, rho)
    return union(*pieces), labels, inside


def split_torus(rng: np.random.Generator) -> tuple[Solid, set[str], np.ndarray]:
    """A whole torus as the union of its four quadrants (cut by planes through its axis)."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    center = rng.uniform(-0.2, 0.2, 3)
    big = rng.uniform(0.15, 0.4)
    small = rng.uniform(0.3, 0.8) * big
    torus = Torus(center, axis, big, small)
    ref = np.cross(axis, rng.normal(size=3))
    ref /= np.linalg.norm(ref)
    side = np.cross(axis, ref)
    phi0 = rng.uniform(0, 2 * np.pi)
    pieces, labels = [], set()
    for k in range(4):
        a0, a1 = phi0 + k * np.pi / 2, phi0 + (k + 1) * np.pi / 2
        u0 = np.cos(a0) * ref + np.sin(a0) * side
        u1 = np.cos(a1) * ref + np.sin(a1) * side
        p0 = _plane_through(center, -np.cross(axis, u0), rng, spread=0.0)
        p1 = _plane_through(center + 0.1 * axis, np.cross(axis, u1), rng, spread=0.0)
        labels |= {f"a{k}", f"b{k}"}
        pieces.append(intersection(leaf(torus, f"tube{k}"), leaf(p0, f"a{k}"), leaf(p1, f"b{k}")))
    theta = rng.uniform(0, 2 * np.pi, 64)
    ring = center + big * (np.cos(theta)[:, None] * ref + np.sin(theta)[:, None] * side)
    tangent = -np.sin(theta)[:, None] * ref + np.cos(theta)[:, None] * side
    inside = _around(rng, ring, tangent, 0.9 * small * np.sqrt(rng.uniform(0, 1, 64)))
    return union(*pieces), labels, inside


def _around(rng, centres, axes, rho) -> np.ndarray:
    """Points at distance ``rho`` from ``centres`` perpendicular to ``axes`` (rows)."""
    axes = np.broadcast_to(axes, centres.shape)
    v = rng.normal(size=centres.shape)
    v -= np.einsum("ij,ij->i", v, axes)[:, None] * axes
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return centres + np.asarray(rho)[:, None] * v


def _disk_points(rng, base, axis, radius, h0, h1) -> np.ndarray:
    h = rng.uniform(h0, h1, 64)
    rho = radius * np.sqrt(rng.uniform(0, 1, 64))
    return _around(rng, base + h[:, None] * axis, axis, rho)


SPLIT_SOLIDS = {"cylinder": split_cylinder, "cone": split_cone, "torus": split_torus}
