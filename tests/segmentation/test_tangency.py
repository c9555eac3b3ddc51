"""Tangent sphere and cylinder: the split of a swallowed cap and the assignment by side."""

import numpy as np
import pytest

from tactile_opt.geometry import Cylinder
from tactile_opt.segmentation import MapState
from tactile_opt.segmentation.tangency import tangent_split

SIGMA = 0.001
R = 0.115


def _ring(rng, n, z_lo, z_hi):
    """Points on the wall of the generic pipe (r = R for z >= 0, the cap below) with noise
    along the normal, shape (n, 3), and their labels."""
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    z = rng.uniform(z_lo, z_hi, n)
    pts = np.empty((n, 3))
    below = z < 0
    rr = np.where(below, np.sqrt(np.maximum(R * R - z * z, 0.0)), R)
    pts[:, 0], pts[:, 1], pts[:, 2] = rr * np.cos(phi), rr * np.sin(phi), z
    normal = pts.copy()
    normal[~below, 2] = 0.0
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    pts += rng.normal(0.0, SIGMA, (n, 1)) * normal
    return pts, np.where(below, "cap", "body")


def _pipe(seed):
    """A body wall touched along its length, the cap's first ring (which the body's
    cylinder explains within 3σ) and a few deeper cap touches."""
    rng = np.random.default_rng(seed)
    parts = [_ring(rng, 90, 0.0, 0.3), _ring(rng, 12, -0.022, -0.008), _ring(rng, 6, -0.08, -0.03)]
    return np.vstack([p for p, _ in parts]), np.concatenate([lab for _, lab in parts])


def test_split_finds_the_tangency_circle():
    pts, lab = _pipe(0)
    cyl = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], R)
    inside = np.abs(cyl.signed_distance(pts)) <= 3 * SIGMA
    split = tangent_split(pts[inside], cyl, SIGMA, extra=pts[~inside], min_points=6)
    assert split is not None and split.side == -1
    assert abs(split.sphere.center[2]) <= 0.01  # the circle lies in the gap above the cap ring
    taken = np.concatenate([lab[inside][split.beyond], lab[~inside][split.extra]])
    body = np.concatenate([pts[inside][split.beyond], pts[~inside][split.extra]])[taken == "body"]
    assert np.all(body[:, 2] <= 5 * SIGMA)  # only body touches the noise puts at the circle


def test_no_split_of_a_plain_cylinder():
    rng = np.random.default_rng(1)
    pts, _ = _ring(rng, 100, 0.0, 0.3)
    cyl = Cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], R)
    assert tangent_split(pts, cyl, SIGMA, min_points=6) is None


@pytest.mark.parametrize(
    "seed", [0, pytest.param(1, marks=pytest.mark.slow), pytest.param(2, marks=pytest.mark.slow)]
)
def test_cap_ring_is_not_swallowed_by_the_cylinder(seed):
    """Touches fed in a random order: the body's cylinder grows long and explains the cap's
    first ring; the map must still find the sphere and give each point to the side of the
    tangency circle it is on (beyond 5σ of the circle, where the noise cannot move a touch
    across)."""
    pts, lab = _pipe(seed)
    order = np.random.default_rng(seed + 10).permutation(pts.shape[0])
    m = MapState(sigma=SIGMA)
    m.extend(pts[order])
    lab = lab[order]
    z = pts[order, 2]
    kinds = {p.kind: p for p in m.primitives}
    assert set(kinds) == {"cylinder", "sphere"}
    cyl, sph = kinds["cylinder"], kinds["sphere"]
    assert not np.any((lab[cyl.indices] == "cap") & (z[cyl.indices] < -5 * SIGMA))
    assert not np.any((lab[sph.indices] == "body") & (z[sph.indices] > 5 * SIGMA))
    assert abs(sph.primitive.radius - R) <= 0.01 * R
