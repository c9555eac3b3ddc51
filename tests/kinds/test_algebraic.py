"""The closed-form fits behind the automatic starts: exact on noise-free points once the axis
is right."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.kinds import local_frame, lookup
from tactile_opt.kinds.algebraic import axis_frames, circle_algebraic, circles_algebraic
from tactile_opt.kinds.cone import cones_for_directions, meridian_cones
from tactile_opt.kinds.elliptic_cylinder import section_ellipses
from tactile_opt.kinds.torus import meridian_starts

seeds = st.integers(0, 2**32 - 1)


@settings(max_examples=20, deadline=None)
@given(seed=seeds)
def test_batched_circles_equal_one_at_a_time(seed: int) -> None:
    rng = np.random.default_rng(seed)
    uv = rng.normal(size=(5, 12, 2))
    w = rng.uniform(0.5, 2.0, 12)
    centres, radii, ok = circles_algebraic(uv, w)
    for i in range(5):
        one = circle_algebraic(uv[i], w)
        assert ok[i] == (one is not None)
        if one is not None:
            assert centres[i] == pytest.approx(one[0], abs=1e-9)
            assert radii[i] == pytest.approx(one[1], abs=1e-9)


@settings(max_examples=20, deadline=None)
@given(seed=seeds)
def test_axis_frames_are_rotations_about_the_axes(seed: int) -> None:
    axes = np.random.default_rng(seed).normal(size=(6, 3))
    frames = axis_frames(axes)
    for a, r in zip(axes, frames, strict=True):
        assert np.allclose(r.T @ r, np.eye(3), atol=1e-12) and np.linalg.det(r) > 0
        assert np.allclose(r[:, 1], a / np.linalg.norm(a))


def _local(name: str, seed: int):  # type: ignore[no-untyped-def]
    prim, pts = lookup(name).random_patch(np.random.default_rng(seed), 20)
    frame = local_frame(pts, np.ones(20))
    return prim, frame, frame.to_local(pts), np.ones(20)


@settings(max_examples=20, deadline=None)
@given(seed=seeds)
def test_meridian_circle_recovers_a_torus_from_its_axis_line(seed: int) -> None:
    torus, frame, pts, w = _local("torus", seed)
    centre = frame.to_local(torus.center[None])
    (theta, _), = meridian_starts(pts, w, centre, torus.axis[None])
    assert theta[5:] * frame.scale == pytest.approx([torus.major_radius, torus.minor_radius])


@settings(max_examples=20, deadline=None)
@given(seed=seeds)
def test_both_cone_fits_recover_a_cone_from_its_axis(seed: int) -> None:
    cone, frame, pts, w = _local("cone", seed)
    apex = frame.to_local(cone.apex[None])[0]
    found = cones_for_directions(pts, w, cone.axis[None])
    found += meridian_cones(pts, w, apex[None] + 0.3 * cone.axis, cone.axis[None])
    assert len(found) == 2
    for got_apex, opening, alpha in found:
        assert alpha == pytest.approx(cone.half_angle, rel=1e-6)
        assert opening == pytest.approx(cone.axis, abs=1e-9)
        assert got_apex == pytest.approx(apex, abs=1e-6)


@settings(max_examples=20, deadline=None)
@given(seed=seeds)
def test_section_conic_recovers_an_elliptic_cylinder_from_its_axis(seed: int) -> None:
    ell, frame, pts, w = _local("elliptic_cylinder", seed)
    ((point, axis, major, a, b),) = section_ellipses(pts, w, ell.axis[None])
    assert axis == pytest.approx(ell.axis)
    offset = frame.to_world(point[None])[0] - ell.point
    assert np.linalg.norm(offset - (offset @ ell.axis) * ell.axis) < 1e-9
    assert np.array([a, b]) * frame.scale == pytest.approx([ell.semi_major, ell.semi_minor])
    assert abs(major @ ell.major_direction) == pytest.approx(1.0)
