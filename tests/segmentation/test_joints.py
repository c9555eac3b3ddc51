"""Detecting a reducer's coaxial cone and an elbow's tangent torus
(:mod:`tactile_opt.segmentation.joints`, the relations of
:mod:`tactile_opt.segmentation.relations`)."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from joint_cases import elbow_pair, reducer_pair

from tactile_opt.fitting import fit
from tactile_opt.geometry import Cylinder
from tactile_opt.geometry.frames import axis_angle
from tactile_opt.segmentation.joints import (
    coaxial_cone,
    coaxial_edge,
    tangent_point,
    tangent_torus,
)
from tactile_opt.segmentation.relations import RELATIONS, detect_relation

SIGMA = 1e-3
SEEDS = st.integers(0, 2**32 - 1)
BY_NAME = {r.name: r for r in RELATIONS}


def _tilted(cyl: Cylinder, angle: float, rng: np.random.Generator) -> tuple[Cylinder, np.ndarray]:
    """``cyl`` turned by ``angle`` [rad] about a random axis through its point, and the rotation."""
    k = rng.standard_normal(3)
    k -= (k @ cyl.axis) * cyl.axis
    k /= np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    rot = np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx
    return Cylinder(cyl.point, rot @ cyl.axis, cyl.radius), rot


def test_the_edge_and_the_tangent_point_of_the_generating_pairs() -> None:
    rng = np.random.default_rng(3)
    cyl, cone, _, _ = reducer_pair(rng, 10, 10, SIGMA)
    edge = coaxial_edge(cyl, cone)
    np.testing.assert_allclose(edge.center, cyl.point, atol=1e-12)
    assert edge.radius == cyl.radius and axis_angle(edge.normal, cyl.axis) < 1e-12
    cyl, tor, _, _ = elbow_pair(rng, 10, 10, SIGMA)
    np.testing.assert_allclose(tangent_point(cyl, tor), cyl.point, atol=1e-12)


@settings(max_examples=8, deadline=None)
@given(seed=SEEDS)
def test_a_reducer_is_detected_and_a_tilted_pipe_is_not(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cyl, _, pc, pk = reducer_pair(rng, 25, 25, SIGMA)
    fc, fk = fit(pc, "cylinder"), fit(pk, "cone")
    assert coaxial_cone(fc, fk, SIGMA)
    joint = detect_relation(BY_NAME["cylinder-coaxial-cone"], fc, fk, pc, pk, SIGMA)
    assert joint is not None
    edge = coaxial_edge(*joint.primitives)
    assert np.linalg.norm(edge.center - cyl.point) < 0.01 * cyl.radius + 10 * SIGMA
    # the pipe turned about its edge centre by 8 combined standard deviations of the fits'
    # axes (at least 5°): no longer coaxial
    ang = np.sqrt(sum(np.trace(f.covariance[3:6, 3:6]) for f in (fc, fk)))
    _, rot = _tilted(cyl, max(np.radians(5.0), 8 * ang), rng)
    pb = (pc - cyl.point) @ rot.T + cyl.point
    fb = fit(pb, "cylinder")
    assert not coaxial_cone(fb, fk, SIGMA)
    assert detect_relation(BY_NAME["cylinder-coaxial-cone"], fb, fk, pb, pk, SIGMA) is None


@settings(max_examples=8, deadline=None)
@given(seed=SEEDS)
@example(seed=152)  # the Gauss–Newton SQP stalls infeasible; the exact-Hessian restart converges
def test_an_elbow_end_is_detected_and_a_shifted_pipe_is_not(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cyl, tor, pc, pt = elbow_pair(rng, 25, 40, SIGMA)
    fc, ft = fit(pc, "cylinder"), fit(pt, "torus")
    assert tangent_torus(fc, ft, SIGMA)
    joint = detect_relation(BY_NAME["cylinder-tangent-torus"], fc, ft, pc, pt, SIGMA)
    assert joint is not None
    # the pipe moved out of the bend's plane by 8 combined standard deviations of the fits'
    # positions (at least 10 mm): no longer tangent
    pos = np.sqrt(sum(np.trace(f.covariance[:3, :3]) for f in (fc, ft)))
    shift = max(0.01, 8 * (pos + SIGMA)) * tor.axis
    fs = fit(pc + shift, "cylinder")
    assert not tangent_torus(fs, ft, SIGMA)
    assert detect_relation(BY_NAME["cylinder-tangent-torus"], fs, ft, pc + shift, pt, SIGMA) is None
    # a pipe of a 10 % larger radius on the same axis: no longer the tube's radius
    wide = Cylinder(cyl.point, cyl.axis, 1.1 * cyl.radius)
    pw = wide.project(pc)
    assert not tangent_torus(fit(pw, "cylinder"), ft, SIGMA)
