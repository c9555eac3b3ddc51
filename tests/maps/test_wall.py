"""The map is the wall: a tip-centre surface offset by the tip radius recovers the wall, on the
side the touches came from (a bore from inside, a bulge from outside)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.environments import junction
from tactile_opt.errors import InvalidInputError
from tactile_opt.exploration import explore
from tactile_opt.geometry import Cylinder, Sphere
from tactile_opt.maps import free_side, wall_primitive
from tactile_opt.probing import GeometricProbe

radii = st.floats(0.05, 0.5)
tips = st.floats(0.001, 0.02)


@settings(max_examples=30, deadline=None)
@given(radius=radii, tip=tips, seed=st.integers(0, 2**31))
def test_a_bore_touched_from_inside_grows_back_to_its_wall(radius, tip, seed) -> None:
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    wall = Cylinder(rng.normal(size=3), axis, radius)
    centre = wall.offset(-tip)  # where the tip centre runs
    pts = centre.sample(rng, 12)
    approach = centre.normal_at(pts)  # moving outwards, onto the wall
    side = free_side(centre, pts, approach=approach)
    assert side == 1
    assert free_side(centre, pts, reference=wall.point) == 1  # the axis is free
    got = wall_primitive(centre, side, tip)
    assert got.radius == pytest.approx(radius, rel=1e-12)


@settings(max_examples=30, deadline=None)
@given(radius=radii, tip=tips, seed=st.integers(0, 2**31))
def test_a_bulge_touched_from_outside_shrinks_back_to_its_wall(radius, tip, seed) -> None:
    rng = np.random.default_rng(seed)
    wall = Sphere(rng.normal(size=3), radius)
    centre = wall.offset(tip)
    pts = centre.sample(rng, 12)
    side = free_side(centre, pts, approach=-centre.normal_at(pts))
    assert side == -1
    assert wall_primitive(centre, side, tip).radius == pytest.approx(radius, rel=1e-12)


@pytest.mark.parametrize(("side", "tip"), [(0, 0.005), (1, -0.001), (1, float("nan"))])
def test_bad_offsets_are_typed_errors(side, tip) -> None:
    with pytest.raises(InvalidInputError):
        wall_primitive(Cylinder([0, 0, 0], [0, 0, 1], 0.1), side, tip)


def test_a_ball_tip_run_is_judged_as_the_wall_against_the_true_walls() -> None:
    env, tip = junction(), 0.005
    probe = GeometricProbe(env, rng=np.random.default_rng(1), noise=0.001, tip_radius=tip)
    rec = explore(env, "best-cone", seed=0, prober=probe, max_touches=150)
    assert rec.identified and rec.extra["tip_radius"] == tip
    truth = env.ground_truth
    for p in rec.primitives:
        assert p.matched_label is not None
        real = truth[p.matched_label].radius
        assert abs(p.dimensions["radius"] - real) <= 0.01 * real  # the wall map
        assert p.side == 1 and p.tip_params[-1] == pytest.approx(p.params[-1] - tip)
