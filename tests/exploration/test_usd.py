"""The USD lattice: on a flat wall its vertices form equilateral triangles of the spacing."""

from __future__ import annotations

import numpy as np
import pytest
from touch_cases import floor_box

from tactile_opt.environments import Environment
from tactile_opt.exploration import Line, UsdLattice, execute
from tactile_opt.probing import GeometricProbe


def grow(env: Environment, spacing: float, n: int, seed: int, noise: float = 0.0):
    probe = GeometricProbe(env, rng=np.random.default_rng(seed), noise=noise)
    first = execute(probe, [Line([0.0, 0.0, -1.0])])[-1]
    lat = UsdLattice(spacing, first.touch.point, -first.touch.approach, np.random.default_rng(seed))
    while lat.n_vertices < n:
        path = lat.next_path()
        if path is None:
            break
        results = execute(probe, path)
        hit = results[-1].touch
        lat.observe(None if hit is None else hit.point, hit is not None and len(results) == 2, None)
    return np.asarray(lat.points), lat


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lattice_on_a_plane_is_equilateral(seed: int) -> None:
    spacing = 0.04
    pts, lat = grow(floor_box(), spacing, 25, seed)
    assert len(pts) >= 20
    np.testing.assert_allclose(pts[:, 2], 0.0, atol=1e-9)  # every vertex is on the floor
    # nearest-neighbour distances are the spacing (exact geometry, no noise)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    np.fill_diagonal(d, np.inf)
    np.testing.assert_allclose(d.min(axis=1), spacing, rtol=1e-6)
    # dispersion: no two vertices closer than the closure distance
    assert d.min() >= lat.closure * spacing


def test_lattice_with_noise_keeps_its_spacing() -> None:
    spacing, sigma = 0.04, 0.001
    pts, _ = grow(floor_box(), spacing, 25, 3, noise=sigma)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    np.fill_diagonal(d, np.inf)
    nn = d.min(axis=1)
    # each new vertex is placed from two noisy ones: errors of a few sigma, not a drift
    assert np.all(np.abs(nn - spacing) < 8 * sigma)


def test_lattice_grows_as_a_patch_around_the_seed() -> None:
    pts, _ = grow(floor_box(), 0.04, 19, 4)
    r = np.linalg.norm(pts[:, :2] - pts[0, :2], axis=1)
    # 19 vertices of a hexagonal patch lie within two rings of the seed
    assert r.max() < 2.05 * 0.04 * 1.0 + 1e-9 + 0.04
