"""Constrained joint fits: constraints hold at the solution, truth is recovered, and the
constraint helps (tangent sphere–cylinder cuts the radius error)."""

from __future__ import annotations

import numpy as np
import pytest
from fitting_cases import NOISE

from tactile_opt.errors import InvalidInputError, TooFewPointsError
from tactile_opt.fitting import (
    fit,
    fit_coaxial_cylinders,
    fit_intersecting_cylinders,
    fit_plane_perpendicular,
    fit_sphere_tangent_cylinder,
)
from tactile_opt.geometry import Cylinder, Plane, Sphere, axis_angle

#: Constraint residual at a converged SQP solution (tol_pr = 1e-12, local units).
FEASIBLE = 1e-10

BORE = Cylinder([0.0, 0.0, 0.0], [0.1, 0.0, 1.0], 0.115)
END = Sphere(BORE.point + 0.2 * BORE.axis, 0.115)
STEP = Cylinder(BORE.point, BORE.axis, 0.09)
BRANCH = Cylinder(BORE.point + 0.1 * BORE.axis, [1.0, 0.2, 0.0], 0.09)
FLOOR = Plane(BORE.point + 0.3 * BORE.axis, BORE.axis)


def _groups(rng: np.random.Generator, noise: float) -> dict[str, np.ndarray]:
    def noisy(p: np.ndarray) -> np.ndarray:
        return p + rng.normal(0.0, noise, p.shape)

    return {
        "bore": noisy(BORE.sample(rng, 15, angle_range=(0, 2.0), height_range=(0.0, 0.2))),
        "end": noisy(END.sample(rng, 10, direction=BORE.axis, cap_angle=1.2)),
        "step": noisy(STEP.sample(rng, 15, angle_range=(1, 3.5), height_range=(-0.3, -0.1))),
        "branch": noisy(BRANCH.sample(rng, 15, angle_range=(0, 2.0), height_range=(0.2, 0.35))),
        "floor": noisy(FLOOR.sample(rng, 10, radius=0.1)),
    }


CASES = [
    (fit_sphere_tangent_cylinder, ("end", "bore"), (END, BORE)),
    (fit_coaxial_cylinders, ("bore", "step"), (BORE, STEP)),
    (fit_intersecting_cylinders, ("bore", "branch"), (BORE, BRANCH)),
    (fit_plane_perpendicular, ("floor", "bore"), (FLOOR, BORE)),
]


@pytest.mark.parametrize(("func", "names", "truth"), CASES)
def test_noise_free_groups_are_recovered(func, names, truth, rng) -> None:  # type: ignore[no-untyped-def]
    g = _groups(rng, 0.0)
    res = func(*(g[n] for n in names))
    assert res.converged, res.status
    assert res.constraint_residual < FEASIBLE
    for got, want in zip(res.primitives, truth, strict=True):
        assert got.isclose(want, atol=1e-8)


@pytest.mark.parametrize(("func", "names", "truth"), CASES)
def test_constraints_hold_on_noisy_data(func, names, truth, rng) -> None:  # type: ignore[no-untyped-def]
    g = _groups(rng, NOISE)
    res = func(*(g[n] for n in names), sigma=NOISE)
    assert res.converged, res.status
    assert res.constraint_residual < FEASIBLE
    a, b = res.primitives
    if func is fit_sphere_tangent_cylinder:
        assert a.radius == pytest.approx(b.radius, abs=1e-12)
        assert b.distance(a.center[None] - b.radius * 0)[0] == pytest.approx(b.radius, abs=1e-9)
    if func is fit_coaxial_cylinders:
        assert axis_angle(a.axis, b.axis) < 1e-9
    if func is fit_plane_perpendicular:
        assert axis_angle(a.normal, b.axis) < 1e-9
    assert all(np.all(np.isfinite(c)) for c in res.covariances)


def test_tangency_reduces_the_radius_error(rng: np.random.Generator) -> None:
    constrained, free = [], []
    for _ in range(30):
        g = _groups(rng, NOISE)
        res = fit_sphere_tangent_cylinder(g["end"], g["bore"], sigma=NOISE)
        constrained.append(res.primitives[1].radius - BORE.radius)
        free.append(fit(g["bore"], "cylinder").primitive.radius - BORE.radius)
    # the end cap adds 10 points of direct radius information: the error must drop clearly
    assert np.sqrt(np.mean(np.square(constrained))) < 0.6 * np.sqrt(np.mean(np.square(free)))


def test_bad_input(rng: np.random.Generator) -> None:
    g = _groups(rng, NOISE)
    with pytest.raises(TooFewPointsError, match="sphere fit needs at least 4 points"):
        fit_sphere_tangent_cylinder(g["end"][:3], g["bore"])
    with pytest.raises(InvalidInputError, match="needs 2 initial primitives, got 1"):
        fit_coaxial_cylinders(g["bore"], g["step"], initial=(BORE,))
    with pytest.raises(InvalidInputError, match=r"points of group 1 must have shape \(N, 3\)"):
        fit_intersecting_cylinders(g["bore"], g["branch"][:, :2])
