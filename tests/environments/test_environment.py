"""Environment variants: irregular walls, elliptic bores, erosion by a ball tip; bad specs."""

from __future__ import annotations

import numpy as np
import pytest

from tactile_opt.environments import Environment, SurfaceSpec, generic, junction
from tactile_opt.errors import ConfigError, OutsideFreeSpaceError
from tactile_opt.geometry import Cylinder, EllipticCylinder, Sphere
from tactile_opt.probing import Workspace


def _rays(env: Environment, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    return np.repeat(env.start[None], n, 0), d / np.linalg.norm(d, axis=1, keepdims=True)


def test_irregular_walls_move_the_contacts_by_about_sigma() -> None:
    env = junction()
    rough = env.with_irregular_walls(0.02, correlation_length=0.05, seed=4)
    o, d = _rays(env, 400, 0)
    ideal, bumpy = env.cast_rays(o, d), rough.cast_rays(o, d)
    both = ideal.hit & bumpy.hit & (ideal.labels == bumpy.labels)
    shift = np.abs(bumpy.t[both] - ideal.t[both]) * np.abs(
        np.einsum("ij,ij->i", d[both], ideal.normals[both])
    )
    sigma = 0.02 * 0.115  # 2 % of the main radius (the lateral's is smaller)
    assert 0.3 * sigma < np.sqrt(np.mean(shift**2)) < 3.0 * sigma
    # same seed, same wall; another seed, another wall
    again = env.with_irregular_walls(0.02, correlation_length=0.05, seed=4).cast_rays(o, d)
    np.testing.assert_array_equal(again.t, bumpy.t)
    other = env.with_irregular_walls(0.02, correlation_length=0.05, seed=5).cast_rays(o, d)
    assert not np.allclose(other.t, bumpy.t)
    # the ground truth stays the ideal primitives
    assert rough.ground_truth["main_bore"] == env.ground_truth["main_bore"]


def test_elliptic_bore_has_the_papers_axes() -> None:
    env = junction().with_elliptic_bore("main_bore", 0.5)
    ell = env.ground_truth["main_bore"]
    assert isinstance(ell, EllipticCylinder)
    assert ell.semi_major / 0.115 == pytest.approx(1.07, abs=0.005)
    assert ell.semi_minor / 0.115 == pytest.approx(0.93, abs=0.005)
    with pytest.raises(ConfigError, match="is a plane, not a cylinder"):
        generic().with_elliptic_bore("top", 0.5)


@pytest.mark.parametrize("r", [0.002, 0.005])
def test_eroded_free_space_keeps_the_tip_off_the_wall(r: float) -> None:
    env = generic()
    eroded = env.eroded(r)
    o, d = _rays(env, 300, 1)
    hits = eroded.cast_rays(o, d)
    centres = hits.points[hits.hit]
    # away from the sharp edge the ball of radius r touches the real wall exactly; near the
    # equator (the seam of the body and the cap, kept in place by the erosion) the composed
    # distance is only a bound on the true one, which is r there as well
    dist = env.signed_distance(centres)
    top = env.ground_truth["top"]
    body = env.ground_truth["body"]
    edge = (np.abs(top.signed_distance(centres)) < 3 * r) & (
        np.abs(body.signed_distance(centres)) < 3 * r
    )
    seam = np.abs(centres[:, 2]) < 3 * r
    np.testing.assert_allclose(dist[~edge & ~seam], -r, atol=1e-9)
    # at the seam the ball never cuts into the real wall by more than the bound's slack
    assert np.all(dist[seam] >= -r - 1e-9)
    assert np.all(dist[seam] <= -r + (3 * r) ** 2 / (2 * (0.115 - r)))


def _spec(**changes):
    base = {
        "name": "t",
        "surfaces": (SurfaceSpec("pipe", Cylinder([0, 0, 0], [0, 0, 1], 0.1)),),
        "free_space": "pipe",
        "workspace": Workspace((0.0, 0.0, 0.0)),
        "start": (0.0, 0.0, -0.1),
    }
    base.update(changes)
    return base


@pytest.mark.parametrize(
    ("changes", "error", "message"),
    [
        ({"surfaces": ()}, ConfigError, "has no surfaces"),
        ({"free_space": "pipe | ball"}, ConfigError, r"names unknown labels \['ball'\]"),
        ({"free_space": "pipe & pipe"}, ConfigError, "uses labels more than once"),
        ({"free_space": "pipe |"}, ConfigError, "free_space: expected a label"),
        (
            {
                "surfaces": (
                    SurfaceSpec("pipe", Cylinder([0, 0, 0], [0, 0, 1], 0.1)),
                    SurfaceSpec("ball", Sphere([0, 0, 0], 0.1)),
                )
            },
            ConfigError,
            r"surfaces not used in free_space: \['ball'\]",
        ),
        (
            {
                "surfaces": (
                    SurfaceSpec("pipe", Cylinder([0, 0, 0], [0, 0, 1], 0.1)),
                    SurfaceSpec("pipe", Sphere([0, 0, 0], 0.1)),
                )
            },
            ConfigError,
            r"duplicate labels \['pipe'\]",
        ),
        ({"start": (0.5, 0.0, 0.0)}, OutsideFreeSpaceError, "is not in the free space"),
    ],
)
def test_bad_environments(changes, error, message) -> None:
    with pytest.raises(error, match=message):
        Environment(**_spec(**changes))


def test_bad_label() -> None:
    with pytest.raises(ConfigError, match="surface label '2pipe' must use letters"):
        SurfaceSpec("2pipe", Sphere([0, 0, 0], 1.0))
