"""Tests of fit(): recovery, invariance, an independent brute-force oracle, warm starts,
weights and bad input."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize
from fitting_cases import KINDS, NOISE, patch
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import (
    ConvergenceError,
    DegenerateError,
    InvalidInputError,
    TooFewPointsError,
    UnknownNameError,
)
from tactile_opt.fitting import FitResult, fit
from tactile_opt.fitting import solvers as solvers_mod
from tactile_opt.geometry import Cylinder, Sphere

#: Noise-free data are fitted to machine precision; the solver tolerance (1e-12 in local
#: units of ~5 cm) and the conditioning of a partial patch leave well under 1e-8 [m].
EXACT = 1e-8


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


@pytest.mark.parametrize("kind", KINDS)
def test_noise_free_points_are_recovered(kind: str, rng: np.random.Generator) -> None:
    prim, pts = patch(kind, rng, 30)
    res = fit(pts, kind)
    assert res.converged, res.status
    assert res.primitive.isclose(prim, atol=EXACT)
    assert res.rms < EXACT
    assert res.residuals.shape == (30,)


@pytest.mark.parametrize("kind", KINDS)
def test_fit_is_invariant_to_rigid_motions(kind: str, rng: np.random.Generator) -> None:
    _, pts = patch(kind, rng, 25)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    rot, shift = _rotation(rng), rng.normal(0.0, 0.5, 3)
    a = fit(pts, kind)
    b = fit(pts @ rot.T + shift, kind)
    # same minimiser: the moved fit is the moved primitive, to the solver's precision
    assert b.primitive.isclose(a.primitive.transformed(rot, shift), atol=1e-7)
    assert b.cost == pytest.approx(a.cost, rel=1e-6)


@pytest.mark.parametrize("kind", ["sphere", "cylinder", "cone", "torus", "elliptic_cylinder"])
def test_agrees_with_brute_force_minimisation_of_the_geometric_distance(
    kind: str, rng: np.random.Generator
) -> None:
    """Oracle: scipy minimises Σ d² written with the *geometry* types' own signed distance
    over their natural parameters, started near the truth."""
    prim, pts = patch(kind, rng, 20)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    cls = type(prim)

    def resid(x: np.ndarray) -> np.ndarray:
        try:
            return cls.from_params(x).signed_distance(pts)
        except InvalidInputError:
            return np.full(len(pts), 1.0)

    brute = scipy.optimize.least_squares(
        resid, prim.to_params(), method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15
    )
    ours = fit(pts, kind)
    brute_cost = float(brute.fun @ brute.fun)
    assert ours.cost <= brute_cost * (1 + 1e-6)
    assert ours.primitive.isclose(cls.from_params(brute.x), atol=1e-6)


@pytest.mark.parametrize("kind", KINDS)
def test_warm_start_reaches_the_same_fit(kind: str, rng: np.random.Generator) -> None:
    prim, pts = patch(kind, rng, 30)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    cold = fit(pts, kind)
    warm = fit(pts, kind, initial=prim)
    again = fit(pts, kind, initial=cold)
    assert warm.n_starts == 1 and again.n_starts == 1
    assert warm.primitive.isclose(cold.primitive, atol=1e-7)
    assert again.iterations <= 2


def test_cylinder_starts_a_cone(rng: np.random.Generator) -> None:
    prim, pts = patch("cone", rng, 30)
    cyl = fit(pts, "cylinder")
    res = fit(pts, "cone", initial=cyl)
    assert res.primitive.isclose(prim, atol=EXACT)


def test_zero_weight_drops_a_point(rng: np.random.Generator) -> None:
    _, pts = patch("cylinder", rng, 20)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    outlier = pts.copy()
    outlier[3] += 0.05
    w = np.ones(20)
    w[3] = 0.0
    dropped = fit(np.delete(pts, 3, axis=0), "cylinder")
    weighted = fit(outlier, "cylinder", weights=w)
    assert weighted.primitive.isclose(dropped.primitive, atol=1e-7)
    assert np.all(np.isfinite(weighted.covariance))


def test_sigma_given_or_estimated(rng: np.random.Generator) -> None:
    _, pts = patch("sphere", rng, 40)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    given_ = fit(pts, "sphere", sigma=2e-3)
    est = fit(pts, "sphere")
    assert not given_.sigma_estimated and given_.sigma == 2e-3
    assert est.sigma_estimated
    # the estimate of a 1 mm noise from 40 points: within ±40 % (χ² with 36 dof, ~4 sd)
    assert 0.6 * NOISE < est.sigma < 1.4 * NOISE
    ratio = given_.std["radius"] / est.std["radius"]
    assert ratio == pytest.approx(2e-3 / est.sigma, rel=1e-9)


def test_result_is_frozen_and_read_only(rng: np.random.Generator) -> None:
    _, pts = patch("cylinder", rng, 12)
    res = fit(pts, "cylinder")
    assert isinstance(res, FitResult)
    with pytest.raises(AttributeError):
        res.rms = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        res.residuals[0] = 1.0
    assert res.covariance.shape == (7, 7)
    assert res.param_names == ("rho", "omega_n", "omega_a", "omega_b", "kappa")


def test_noisy_plane_patch_fitted_as_sphere_degrades_gracefully(rng: np.random.Generator) -> None:
    """Nearly flat data: the faithful parameterisation gives a small curvature, not a blow-up."""
    pts = np.column_stack([rng.uniform(-0.1, 0.1, (30, 2)), rng.normal(0.0, NOISE, 30)])
    res = fit(pts, "sphere")
    plane = fit(pts, "plane")
    assert res.converged, res.status
    assert res.cost <= plane.cost * (1 + 1e-9)
    assert res.primitive.radius > 1.0  # metres: much flatter than any bore


def test_strict_mode_raises_when_the_solver_fails(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    _, pts = patch("cylinder", rng, 12)
    original = solvers_mod.CompiledFit.solve

    def failing(self, theta0, p):  # type: ignore[no-untyped-def]
        out = original(self, theta0, p)
        return solvers_mod.SolveOutput(out.theta, out.cost, False, "Maximum_Iterations", 100)

    monkeypatch.setattr(solvers_mod.CompiledFit, "solve", failing)
    loose = fit(pts, "cylinder")
    assert not loose.converged and "Maximum_Iterations" in loose.status
    with pytest.raises(ConvergenceError, match="cylinder fit did not converge: Maximum"):
        fit(pts, "cylinder", strict=True)


_LINE = np.column_stack([np.linspace(0, 1, 10), 2 * np.linspace(0, 1, 10), np.zeros(10)])
_FLAT = np.column_stack([np.random.default_rng(0).uniform(size=(10, 2)), np.zeros(10)])
_GOOD = Sphere([0, 0, 0], 0.1).sample(np.random.default_rng(1), 10)

BAD_INPUT = [
    (np.zeros((4, 2)), "sphere", {}, InvalidInputError, r"points must have shape \(N, 3\)"),
    (np.full((10, 3), np.nan), "sphere", {}, InvalidInputError, "points must be finite; row 0"),
    (_GOOD[:3], "sphere", {}, TooFewPointsError, "sphere fit needs at least 4 points"),
    (_GOOD[:4], "cylinder", {}, TooFewPointsError, "cylinder fit needs at least 5 points"),
    (np.ones((10, 3)), "plane", {}, DegenerateError, "points are coincident"),
    (_LINE, "plane", {}, DegenerateError, "points are collinear; a plane is undetermined"),
    (_FLAT, "cylinder", {}, DegenerateError, "points are coplanar; a cylinder is undetermined"),
    (_GOOD, "ellipse", {}, UnknownNameError, "unknown fit kind 'ellipse'; valid: cone, cylinder"),
    (_GOOD, "sphere", {"weights": np.ones(9)}, InvalidInputError, r"weights must have shape \(10,"),
    (_GOOD, "sphere", {"weights": -np.ones(10)}, InvalidInputError, "weights must be finite and"),
    (
        _GOOD,
        "sphere",
        {"weights": np.r_[np.ones(3), np.zeros(7)]},
        TooFewPointsError,
        "at least 4 points with positive weight, got 3",
    ),
    (_GOOD, "sphere", {"sigma": 0.0}, InvalidInputError, "sigma must be finite and > 0"),
    (_GOOD, "sphere", {"initial": "x"}, InvalidInputError, "initial must be a FitResult or a Prim"),
    (
        _GOOD,
        "sphere",
        {"initial": Cylinder([0, 0, 0], [0, 0, 1], 0.1)},
        InvalidInputError,
        "initial primitive of kind 'cylinder' cannot start a 'sphere' fit",
    ),
    (_GOOD, "sphere", {"method": "newton"}, UnknownNameError, "unknown fit method 'newton'"),
]


@pytest.mark.parametrize(("points", "kind", "kwargs", "error", "message"), BAD_INPUT)
def test_bad_input_raises_a_specific_error(points, kind, kwargs, error, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(error, match=message):
        fit(points, kind, **kwargs)


@settings(max_examples=15, deadline=None)
@given(
    radius=st.floats(0.05, 0.15),
    arc=st.floats(np.radians(60), np.radians(200)),
    n=st.integers(8, 40),
    seed=st.integers(0, 2**32 - 1),
)
def test_cylinder_recovered_from_partial_arcs(radius: float, arc: float, n: int, seed: int) -> None:
    """Property: noise-free points on any 60°–200° arc of a bore-sized cylinder are fitted
    exactly from the automatic initialisation."""
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    cyl = Cylinder(rng.normal(0.0, 0.2, 3), axis, radius)
    start = rng.uniform(0, 2 * np.pi)
    pts = cyl.sample(rng, n, angle_range=(start, start + arc), height_range=(-0.05, 0.05))
    res = fit(pts, "cylinder")
    assert res.primitive.isclose(cyl, atol=1e-7)
