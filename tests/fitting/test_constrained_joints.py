"""Joint fits of the fittings' joints: a reducer's cylinder coaxial with its cone, an elbow's
cylinder tangent to its torus, a whole eccentric reducer (:mod:`tactile_opt.fitting.constrained`).

Tolerances come from the noise: a recovered dimension is within ``N_STD`` standard deviations
of the joint fit's own covariance, which is computed from σ = 1 mm.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from joint_cases import eccentric_triple, elbow_pair, elbow_triple, reducer_pair

from tactile_opt.errors import InvalidInputError
from tactile_opt.fitting import (
    fit,
    fit_cylinder_coaxial_cone,
    fit_cylinder_tangent_torus,
    fit_eccentric_reducer,
    fit_elbow,
)
from tactile_opt.geometry.frames import axis_angle

SIGMA = 1e-3
N_STD = 5.0
SEEDS = st.integers(0, 2**32 - 1)


def _std(cov: np.ndarray, i: int) -> float:
    return float(np.sqrt(cov[i, i]))


@settings(max_examples=10, deadline=None)
@given(seed=SEEDS)
def test_reducer_joint_fit_recovers_the_generating_pair(seed: int) -> None:
    rng = np.random.default_rng(seed)
    cyl, cone, pc, pk = reducer_pair(rng, 20, 20, SIGMA)
    joint = fit_cylinder_coaxial_cone(pc, pk, sigma=SIGMA)
    assert joint.converged, joint.status
    c2, k2 = joint.primitives
    assert abs(c2.radius - cyl.radius) <= N_STD * _std(joint.covariances[0], 6)
    assert abs(k2.half_angle - cone.half_angle) <= N_STD * _std(joint.covariances[1], 6)
    # the constraint holds: one axis line
    assert axis_angle(c2.axis, k2.axis) < 1e-6
    q = k2.apex - c2.point
    assert np.linalg.norm(q - (q @ c2.axis) * c2.axis) < 1e-6
    assert joint.rms < 2 * SIGMA


@settings(max_examples=10, deadline=None)
@given(seed=SEEDS)
def test_elbow_joint_fit_recovers_the_generating_pair(seed: int) -> None:
    rng = np.random.default_rng(seed)
    _, tor, pc, pt = elbow_pair(rng, 20, 30, SIGMA)
    joint = fit_cylinder_tangent_torus(pc, pt, sigma=SIGMA)
    assert joint.converged, joint.status
    c2, t2 = joint.primitives
    cov = joint.covariances[1]
    assert abs(t2.major_radius - tor.major_radius) <= N_STD * _std(cov, 6)
    assert abs(t2.minor_radius - tor.minor_radius) <= N_STD * _std(cov, 7)
    # the constraint holds: same radius, axis in the bend's plane, tangent to its centre circle
    assert abs(c2.radius - t2.minor_radius) < 1e-6
    assert abs(c2.axis @ t2.axis) < 1e-6
    q = t2.center - c2.point
    assert abs(q @ t2.axis) < 1e-6
    assert abs(np.linalg.norm(q - (q @ c2.axis) * c2.axis) - t2.major_radius) < 1e-6


def _sparse_errors(seed: int) -> dict[str, tuple[float, float]]:
    """(joint, independent) errors of the shared dimensions on sparse half-arc touches."""
    rng = np.random.default_rng(seed)
    _, cone, pc, pk = reducer_pair(rng, 10, 10, SIGMA, arc=np.pi)
    fc, fk = fit(pc, "cylinder"), fit(pk, "cone")
    j = fit_cylinder_coaxial_cone(pc, pk, sigma=SIGMA, initial=(fc.primitive, fk.primitive))
    out = {"half_angle": (abs(j.primitives[1].half_angle - cone.half_angle),
                          abs(fk.primitive.half_angle - cone.half_angle))}
    _, tor, pc, pt = elbow_pair(rng, 10, 14, SIGMA, tube_arc=np.pi)
    fc, ft = fit(pc, "cylinder"), fit(pt, "torus")
    j = fit_cylinder_tangent_torus(pc, pt, sigma=SIGMA, initial=(fc.primitive, ft.primitive))
    for name in ("major_radius", "minor_radius"):
        truth = getattr(tor, name)
        out[name] = (abs(getattr(j.primitives[1], name) - truth) / truth,
                     abs(getattr(ft.primitive, name) - truth) / truth)
    return out


def test_joint_fits_beat_independent_fits_on_sparse_touches() -> None:
    """10 + 10 (reducer) and 10 + 14 (elbow) touches over half the circumference, 12 seeds:
    the joint fit's mean error on the shared dimensions is below the independent fits'."""
    errors = [_sparse_errors(1000 + s) for s in range(12)]
    for name in ("half_angle", "major_radius", "minor_radius"):
        joint = np.mean([e[name][0] for e in errors])
        alone = np.mean([e[name][1] for e in errors])
        assert joint < alone, (name, joint, alone)


def test_joint_fits_take_exactly_their_groups() -> None:
    rng = np.random.default_rng(0)
    _, _, pc, pk = reducer_pair(rng, 10, 10, SIGMA)
    with pytest.raises(InvalidInputError, match="needs 2 initial primitives, got 1"):
        fit_cylinder_coaxial_cone(pc, pk, initial=(fit(pc, "cylinder").primitive,))
    with pytest.raises(InvalidInputError, match="points of group 1"):
        fit_cylinder_tangent_torus(pc, np.full((10, 3), np.nan))


@settings(max_examples=6, deadline=None)
@given(seed=SEEDS)
def test_whole_elbow_fit_recovers_the_generating_triple(seed: int) -> None:
    rng = np.random.default_rng(seed)
    (_, tor, _), groups = elbow_triple(rng, 15, 30, SIGMA)
    joint = fit_elbow(*groups, sigma=SIGMA)
    assert joint.converged, joint.status
    leg1, t2, leg2 = joint.primitives
    cov = joint.covariances[1]
    assert abs(t2.major_radius - tor.major_radius) <= N_STD * _std(cov, 6)
    assert abs(t2.minor_radius - tor.minor_radius) <= N_STD * _std(cov, 7)
    for leg in (leg1, leg2):  # both legs tangent to the one bend
        q = t2.center - leg.point
        assert abs(leg.radius - t2.minor_radius) < 1e-6 and abs(leg.axis @ t2.axis) < 1e-6
        assert abs(np.linalg.norm(q - (q @ leg.axis) * leg.axis) - t2.major_radius) < 1e-6


def _flat_line_gap(pipes, cone) -> float:
    """Largest distance [m] of the cone's apex, and of a point 1 m along the first pipe's axis
    from it, to either pipe's surface: both on the pipes' line of contact when it is a
    generatrix through the apex."""
    d = pipes[0].axis if float(pipes[0].axis @ cone.axis) >= 0 else -pipes[0].axis
    pts = np.array([cone.apex, cone.apex + d])
    return float(max(np.abs(p.signed_distance(pts)).max() for p in (*pipes, cone)))


@settings(max_examples=8, deadline=None)
@given(seed=SEEDS)
def test_whole_eccentric_reducer_fit_recovers_the_generating_triple(seed: int) -> None:
    rng = np.random.default_rng(seed)
    (c1, cone, c2), groups = eccentric_triple(rng, 20, 30, SIGMA)
    free = tuple(fit(g, k).primitive for g, k in zip(groups, ("cylinder", "cone", "cylinder"),
                                                     strict=True))
    joint = fit_eccentric_reducer(*groups, sigma=SIGMA, initial=free)
    assert joint.converged, joint.status
    p1, k2, p2 = joint.primitives
    for got, true, cov in ((p1, c1, joint.covariances[0]), (p2, c2, joint.covariances[2])):
        assert abs(got.radius - true.radius) <= N_STD * _std(cov, 6)
    assert abs(k2.half_angle - cone.half_angle) <= N_STD * _std(joint.covariances[1], 6)
    # the constraint holds: parallel pipes touching along a generatrix of the taper through
    # its apex, the taper's axis at its half-angle from the pipes'
    assert axis_angle(p1.axis, p2.axis) < 1e-6
    assert abs(axis_angle(p1.axis, k2.axis) - k2.half_angle) < 1e-6
    assert _flat_line_gap((p1, p2), k2) < 1e-6
    assert joint.rms < 2 * SIGMA


def test_the_generating_eccentric_reducer_satisfies_the_constraint() -> None:
    """On exact points the joint fit started from the truth stays there (the constraint holds
    at the generating triple); a taper started 5 % off in half-angle is brought back."""
    rng = np.random.default_rng(11)
    truth, groups = eccentric_triple(rng, 20, 30, 0.0)
    assert _flat_line_gap((truth[0], truth[2]), truth[1]) < 1e-12
    joint = fit_eccentric_reducer(*groups, sigma=SIGMA, initial=truth)
    assert joint.converged and joint.rms < 1e-9
    cone = truth[1]
    off = type(cone)(cone.apex, cone.axis, 1.05 * cone.half_angle)
    joint = fit_eccentric_reducer(*groups, sigma=SIGMA, initial=(truth[0], off, truth[2]))
    assert joint.converged and abs(joint.primitives[1].half_angle - cone.half_angle) < 1e-7
