"""Perturbed (irregular) walls: statistics of the field, derivatives, exact casting."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_cases import (
    HALF_LENGTH,
    LATERAL_RADIUS,
    LATERAL_TILT,
    MAIN_RADIUS,
    points3,
    unit3,
)
from hypothesis import given, settings

from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry import Cone, Cylinder, EllipticCylinder, Plane, Sphere, Torus
from tactile_opt.geometry.csg import intersection, leaf, union
from tactile_opt.geometry.perturbation import STEP_FRACTION, PerturbedSurface

ELL = 0.05  # correlation length [m]
#: Required accuracy of a crossing on a perturbed wall [m].
WALL_TOL = 1e-9


def perturbed_junction(fraction=0.01, seed=0):
    seeds = np.random.SeedSequence(seed).spawn(4)
    lateral_axis = [np.sin(LATERAL_TILT), 0.0, np.cos(LATERAL_TILT)]
    walls = {
        "main": Cylinder([0, 0, 0], [0, 0, 1], MAIN_RADIUS),
        "lateral": Cylinder([0, 0, 0], lateral_axis, LATERAL_RADIUS),
        "bottom": Plane([0, 0, -HALF_LENGTH], [0, 0, -1]),
        "top": Plane([0, 0, HALF_LENGTH], [0, 0, 1]),
    }
    leaves = [
        leaf(
            PerturbedSurface.relative(
                w, fraction, correlation_length=ELL, seed=s, reference_size=MAIN_RADIUS
            ),
            name,
        )
        for (name, w), s in zip(walls.items(), seeds, strict=True)
    ]
    return intersection(union(leaves[0], leaves[1]), leaves[2], leaves[3])


PJ = perturbed_junction()


def test_spatial_standard_deviation_matches_sigma():
    """Over a wall patch much larger than ℓ every mode has mean square 1/2, so the spatial
    variance of h estimates σ². Its scatter is that of a variance over the number of
    independent patches, n_eff ≈ area / (2π ℓ²): relative std sqrt(2 / n_eff) per seed,
    sqrt(2 / (n_eff K)) over K seeds; we allow 4 of those."""
    base = Cylinder([0, 0, 0], [0, 0, 1], MAIN_RADIUS)
    sigma = 0.01 * MAIN_RADIUS
    rng = np.random.default_rng(1)
    pts = base.sample(rng, 20000, height_range=(-1.0, 1.0))
    n_eff = (2 * np.pi * MAIN_RADIUS * 2.0) / (2 * np.pi * ELL**2)
    seeds = 8
    variances = [
        np.var(PerturbedSurface(base, sigma, ELL, seed).displacement(pts)) for seed in range(seeds)
    ]
    rel = np.mean(variances) / sigma**2 - 1.0
    assert abs(rel) < 4.0 * np.sqrt(2.0 / (n_eff * seeds))


def test_pointwise_variance_over_seeds_matches_sigma():
    """At a fixed point, E[h²] = σ² over seeds exactly; with K seeds the estimate of the
    variance has relative std about sqrt(2/K) (h is near Gaussian): allow 4 of those."""
    base = Sphere([0, 0, 0], 0.2)
    k = 400
    pts = np.array([[0.2, 0, 0], [0, -0.2, 0]])
    h = np.array([PerturbedSurface(base, 1e-3, ELL, s).displacement(pts) for s in range(k)])
    rel = np.mean(h**2, axis=0) / 1e-6 - 1.0
    assert np.all(np.abs(rel) < 4.0 * np.sqrt(2.0 / k))


def test_deterministic_and_seed_dependent():
    base = Plane([0, 0, 0], [0, 0, 1])
    pts = np.random.default_rng(0).uniform(-1, 1, (50, 3))
    a = PerturbedSurface(base, 1e-3, ELL, 5).displacement(pts)
    b = PerturbedSurface(base, 1e-3, ELL, np.random.SeedSequence(5)).displacement(pts)
    c = PerturbedSurface(base, 1e-3, ELL, 6).displacement(pts)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


@settings(max_examples=50, deadline=None)
@given(point=points3)
def test_amplitude_bound_and_normal_is_unit_gradient(point):
    surf = PerturbedSurface.relative(
        Cylinder([0, 0, 0], [0, 0, 1], MAIN_RADIUS), 0.02, correlation_length=ELL, seed=3
    )
    if np.linalg.norm(point[:2]) < 1e-3:  # the base distance is not differentiable on the axis
        return
    assert abs(surf.displacement(point)[0]) <= surf.bound
    # central differences: error O(step² f''') with f''' ~ σ/ℓ³ + 1/ρ²: step 1e-6 gives ~1e-9
    step = 1e-6
    grad = np.array(
        [
            (surf.signed_distance(point + e)[0] - surf.signed_distance(point - e)[0]) / (2 * step)
            for e in np.eye(3) * step
        ]
    )
    np.testing.assert_allclose(surf.normal_at(point)[0], grad / np.linalg.norm(grad), atol=1e-6)


def test_relative_reference_sizes():
    cyl = Cylinder([0, 0, 0], [0, 0, 1], 0.1)
    assert PerturbedSurface.relative(cyl, 0.01, correlation_length=ELL, seed=0).sigma == 0.001
    tor = Torus([0, 0, 0], [0, 0, 1], 0.3, 0.05)
    assert PerturbedSurface.relative(tor, 0.02, correlation_length=ELL, seed=0).sigma == 0.001
    ell = EllipticCylinder.from_eccentricity([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.1, 0.5)
    surf = PerturbedSurface.relative(ell, 0.01, correlation_length=ELL, seed=0)
    assert surf.sigma == pytest.approx(0.001)
    assert surf.kind == "elliptic_cylinder" and surf.dimensions() == ell.dimensions()
    plane = Plane([0, 0, 0], [0, 0, 1])
    assert (
        PerturbedSurface.relative(
            plane, 0.01, correlation_length=ELL, seed=0, reference_size=0.2
        ).sigma
        == 0.002
    )


BAD = [
    (
        lambda: PerturbedSurface("cyl", 1e-3, ELL, 0),
        InvalidInputError,
        r"base must be a Primitive, got str",
    ),
    (
        lambda: PerturbedSurface(Sphere([0, 0, 0], 1), 0.0, ELL, 0),
        InvalidInputError,
        r"PerturbedSurface sigma must be finite and > 0, got 0.0",
    ),
    (
        lambda: PerturbedSurface(Sphere([0, 0, 0], 1), 1e-3, np.nan, 0),
        InvalidInputError,
        r"correlation_length must be finite and > 0, got nan",
    ),
    (
        lambda: PerturbedSurface(Sphere([0, 0, 0], 1), 1e-3, ELL, 0, n_modes=0),
        InvalidInputError,
        r"n_modes must be >= 1, got 0",
    ),
    (
        lambda: PerturbedSurface(Sphere([0, 0, 0], 1), 1e-3, ELL, 1.5),
        InvalidInputError,
        r"seed must be an int or a SeedSequence, got 1.5",
    ),
    (
        lambda: PerturbedSurface.relative(
            Plane([0, 0, 0], [0, 0, 1]), 0.01, correlation_length=ELL, seed=0
        ),
        InvalidInputError,
        r"reference_size is required for a plane \(it has no radius\)",
    ),
    (
        lambda: PerturbedSurface.relative(
            Cone([0, 0, 0], [0, 0, 1], 0.3), 0.01, correlation_length=ELL, seed=0
        ),
        InvalidInputError,
        r"reference_size is required for a cone",
    ),
    (
        lambda: PerturbedSurface(Torus([0, 0, 0], [0, 0, 1], 0.1, 0.09), 1e-3, ELL, 0),
        InvalidInputError,
        r"too large for a torus with major_radius 0.1 m",
    ),
]


@pytest.mark.parametrize(("build", "error", "message"), BAD)
def test_bad_perturbations(build, error, message):
    with pytest.raises(error, match=message):
        build()


def _perturbed_value(solid, idx, points):
    out = np.full(points.shape[0], np.nan)
    for k, lf in enumerate(solid.leaves):
        sel = idx == k
        out[sel] = lf.surface.signed_distance(points[sel])
    return out


def _no_earlier_change(solid, along, s_hit, step):
    s = np.arange(1e-7, s_hit - 1e-7, step)
    if s.size:
        inside = solid.contains(along(s))
        assert np.all(inside == inside[0])


@settings(max_examples=40, deadline=None)
@given(origin=points3, direction=unit3)
def test_perturbed_ray_hit_is_on_the_wall_and_first(origin, direction):
    origin = origin * np.array([0.25, 0.25, 3.0])  # cover the bores, both ends of the slab
    hits = PJ.cast_rays(origin, direction, max_distance=2.5)
    if not hits.hit[0]:
        _no_earlier_change(PJ, lambda s: origin + s[:, None] * direction, 2.5, ELL / 40)
        return
    assert abs(_perturbed_value(PJ, hits.leaf_index, hits.points)[0]) < WALL_TOL
    # a dense grid (ℓ/40, five times finer than the casting step) sees no earlier change
    _no_earlier_change(PJ, lambda s: origin + s[:, None] * direction, hits.t[0], ELL / 40)


@settings(max_examples=25, deadline=None)
@given(start=points3, center=points3, axis=unit3)
def test_perturbed_arc_hit_is_on_the_wall_and_first(start, center, axis):
    q = start - center
    radial = q - (q @ axis) * axis
    radius = float(np.linalg.norm(radial))
    if radius < 1e-2:
        return
    hits = PJ.cast_arcs(start, center, axis)
    e1 = radial / radius
    e2 = np.cross(axis, e1)
    foot = start - radial

    def along(theta):
        return foot + radius * (np.cos(theta)[:, None] * e1 + np.sin(theta)[:, None] * e2)

    s_end = hits.angle[0] if hits.hit[0] else 2 * np.pi
    if hits.hit[0]:
        assert abs(_perturbed_value(PJ, hits.leaf_index, hits.points)[0]) < WALL_TOL
    _no_earlier_change(PJ, along, s_end, ELL / 40 / radius)


def test_casting_every_perturbed_kind():
    rng = np.random.default_rng(2)
    kinds = [
        Plane([0, 0, 0.1], [0, 0, 1]),
        Sphere([0, 0, 0], 0.2),
        Cylinder([0, 0, 0], [0, 1, 0], 0.2),
        Cone([0, 0, -0.5], [0, 0, 1], 0.5),
        Torus([0.15, 0, 0], [0, 1, 0], 0.15, 0.05),
        EllipticCylinder.from_eccentricity([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.2, 0.5),
    ]
    d = rng.normal(size=(40, 3))
    for k, prim in enumerate(kinds):
        surf = PerturbedSurface(prim, 2e-3, ELL, k)
        solid = leaf(surf, "wall")
        o = np.array([[0.15, 0.0, 0.0]]) if isinstance(prim, Torus) else np.zeros((1, 3))
        hits = solid.cast_rays(o, d, max_distance=3.0)
        assert hits.hit.any()
        assert np.all(np.abs(surf.signed_distance(hits.points[hits.hit])) < WALL_TOL)
        for i in np.nonzero(hits.hit)[0][:5]:
            s = np.arange(1e-7, hits.t[i] - 1e-7, STEP_FRACTION * ELL / 5)
            inside = solid.contains(o + s[:, None] * (d[i] / np.linalg.norm(d[i])))
            assert np.all(inside == inside[0])


def test_perturbed_normals_are_outward_for_the_free_space():
    rng = np.random.default_rng(4)
    d = rng.normal(size=(200, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hits = PJ.cast_rays(np.zeros((200, 3)), d)
    assert hits.hit.all()
    assert np.all(np.einsum("ij,ij->i", hits.normals, d) > 0)
