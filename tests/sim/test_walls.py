"""Wall tiles: on the surface, and MuJoCo's wall agrees with the geometric one."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import generic, junction
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry.frames import orthonormal_frame
from tactile_opt.sim.walls import corridor_tiles, quaternion_from_matrix


def test_tiles_lie_on_the_wall_and_face_the_free_space():
    env = junction()
    path = np.array([[0.0, 0.0, -0.6], [0.2, 0.0, -0.6]])
    tiles = corridor_tiles(env.solid, ("main_bore", "lateral_bore"), path, reach=0.015)
    assert len(tiles) > 20
    # the wall point of a tile is on the free-space boundary, the box behind it in the wall
    sd = np.abs(env.signed_distance(tiles.wall_points))
    assert sd.max() < 1e-9
    assert not env.contains(tiles.centers).any()
    assert env.contains(tiles.wall_points - 1e-4 * tiles.normals).all()
    dist = np.min(np.linalg.norm(tiles.wall_points[:, None] - path[None], axis=2), axis=1)
    assert dist.min() >= 0.0


def test_empty_corridor_gives_no_tiles():
    env = generic()
    tiles = corridor_tiles(env.solid, None, [[0.0, 0.0, 0.1], [0.0, 0.01, 0.1]], reach=0.01)
    assert len(tiles) == 0


@pytest.mark.parametrize(
    ("kwargs", "match"), [({"reach": 0.0}, "reach"), ({"spacing": -1}, "spacing")]
)
def test_bad_corridor_raises(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        corridor_tiles(generic().solid, None, [[0.0, 0.0, 0.1]], **kwargs)


def test_quaternion_matches_mujoco():
    mujoco = pytest.importorskip("mujoco")
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = rng.normal(size=3)
        u, v = orthonormal_frame(n)
        r = np.column_stack([u, v, n / np.linalg.norm(n)])
        ours = quaternion_from_matrix(r[None])[0]
        ref = np.zeros(4)
        mujoco.mju_mat2Quat(ref, r.ravel())
        assert min(np.abs(ours - ref).max(), np.abs(ours + ref).max()) < 1e-12


@pytest.mark.sim
@pytest.mark.parametrize("name", ["junction", "generic"])
def test_mujoco_wall_matches_geometric_wall(name):
    """Rays cast by MuJoCo against the tiles hit where exact casting hits the wall: the faceting
    error is about h²/(2R) = 0.03 mm for tiles 2.5 mm apart on R = 0.09 m."""
    import mujoco

    from tactile_opt.sim import MujocoProber
    from tactile_opt.sim.controller import LinePath
    from tactile_opt.sim.mjcf import TILE_GROUP

    env = junction() if name == "junction" else generic()
    pr = MujocoProber(env, rng=np.random.default_rng(0))
    rng = np.random.default_rng(1)
    errors = []
    group = np.zeros(6, dtype=np.uint8)
    group[TILE_GROUP] = 1
    gid = np.zeros(1, dtype=np.int32)
    for _ in range(8):
        d = rng.normal(size=3)
        d[2] *= 0.3
        d /= np.linalg.norm(d)
        o = pr.true_position
        hit = env.cast_rays(o[None], d[None])
        path = LinePath(o, d, float(hit.t[0]) + 0.005)
        pr._place_tiles(path.polyline(0.004), np.asarray(hit.points[0]))
        mujoco.mj_forward(pr.model, pr.data)
        for _ in range(10):
            o2 = o + rng.normal(0.0, 0.003, 3)
            exact = env.cast_rays(o2[None], d[None])
            t = mujoco.mj_ray(pr.model, pr.data, o2, d, group, 1, -1, gid)
            errors.append(abs(t - float(exact.t[0])))
    errors = np.array(errors)
    assert np.median(errors) < 5e-5
    assert errors.max() < 3e-4


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0.003, 0.03))
def test_corridor_mask_contains_the_exact_one_and_little_more(seed, radius):
    """The k-d tree mask holds every point within ``radius`` of the polyline and none beyond
    ``radius (1 + 1/16)`` (the resampling bound)."""
    from tactile_opt.sim.walls import _near_polyline, _segment_distance

    rng = np.random.default_rng(seed)
    path = np.cumsum(rng.normal(0.0, 0.02, (int(rng.integers(2, 12)), 3)), axis=0)
    pts = path[rng.integers(0, len(path), 600)] + rng.normal(0.0, 0.02, (600, 3))
    exact = _segment_distance(pts, path)
    mask = _near_polyline(pts, path, radius)
    assert np.all(mask[exact <= radius])
    assert np.all(exact[mask] <= radius * (1 + 1 / 16) + 1e-12)
