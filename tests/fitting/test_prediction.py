"""Exact distance Jacobians and prediction standard deviations of a fit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fitting_cases import KINDS, NOISE, patch
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tactile_opt.errors import ConvergenceError, InvalidInputError
from tactile_opt.fitting import fit
from tactile_opt.fitting.parameterisations import finite_difference_jacobian, primitive_from_minimal
from tactile_opt.fitting.prediction import (
    QUERY_BLOCK,
    distance_jacobian,
    natural_distance_gradients,
    prediction_std,
)

SEEDS = st.integers(0, 2**32 - 1)


def _fitted(kind: str, seed: int, n: int = 30):
    rng = np.random.default_rng(seed)
    _, pts = patch(kind, rng, n)
    noisy = pts + rng.normal(0.0, NOISE, pts.shape)
    try:
        res = fit(noisy, kind, sigma=NOISE)
    except ConvergenceError:  # a torus patch from a bad start: nothing to differentiate
        assume(False)
    # off the fitted points by ~1 cm (the gates' range: a cone's residual is the geometric
    # distance only on its own nappe, away from the apex)
    queries = noisy[:5] + rng.normal(0.0, 0.01, (5, 3))
    return res, noisy, queries


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=10, deadline=None)
@given(seed=SEEDS)
def test_jacobian_agrees_with_central_differences(kind: str, seed: int) -> None:
    """The oracle: central differences of the primitive rebuilt from perturbed minimal
    parameters, in the sign of the fit's residuals (along the parameterisation's normal)."""
    res, pts, x = _fitted(kind, seed)
    sign = float(np.sign(res.residuals @ res.primitive.signed_distance(pts)))

    def dist(theta: np.ndarray) -> np.ndarray:
        return primitive_from_minimal(kind, theta, res.reference, res.frame).signed_distance(x)

    fd = sign * finite_difference_jacobian(dist, res.minimal_params, 1e-6)
    exact = distance_jacobian(res, x)
    np.testing.assert_allclose(exact, fd, atol=1e-6 * max(1.0, float(np.abs(fd).max())))


@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=10, deadline=None)
@given(seed=SEEDS)
def test_std_at_the_fitted_points_sums_to_the_parameter_count(kind: str, seed: int) -> None:
    """``Σ_i g_i Σ g_iᵀ / σ² = tr(J (JᵀJ)⁻¹ Jᵀ) = dof`` at the fit's own points (the trace of
    the hat matrix), an identity of the exact Jacobian."""
    res, pts, _ = _fitted(kind, seed)
    assume(bool(np.all(np.isfinite(res.minimal_covariance))))  # else inf: tested below
    s = prediction_std(res, pts)
    assert float(np.sum(s**2)) / NOISE**2 == pytest.approx(res.dof, rel=1e-6)


@pytest.mark.parametrize("kind", ["plane", "sphere", "cylinder"])
@settings(max_examples=10, deadline=None)
@given(seed=SEEDS)
def test_std_agrees_with_the_natural_parameter_route(kind: str, seed: int) -> None:
    """An independent route: natural-parameter gradients by central differences with the
    natural covariance ``Σ_nat = G Σ_min Gᵀ``."""
    res, _, x = _fitted(kind, seed)
    g = natural_distance_gradients(res.primitive, x)
    route = np.sqrt(np.einsum("ij,jk,ik->i", g, res.covariance, g))
    np.testing.assert_allclose(prediction_std(res, x), route, rtol=1e-3)


def test_large_queries_are_evaluated_in_blocks_with_the_same_values() -> None:
    res, _, _ = _fitted("cylinder", 3)
    x = np.random.default_rng(4).normal(0.0, 0.2, (2 * QUERY_BLOCK + 7, 3))
    whole = prediction_std(res, x)
    one_by_one = np.concatenate([prediction_std(res, xi[None, :]) for xi in x[::25]])
    np.testing.assert_allclose(whole[::25], one_by_one, rtol=1e-12)
    assert distance_jacobian(res, x).shape == (x.shape[0], res.dof)


def test_a_singular_covariance_predicts_infinite_std() -> None:
    res, pts, _ = _fitted("sphere", 5)
    bad = dataclasses.replace(res, minimal_covariance=np.full((res.dof, res.dof), np.inf))
    assert np.all(np.isinf(prediction_std(bad, pts[:3])))


@pytest.mark.parametrize(
    ("points", "message"),
    [
        (np.zeros((3, 2)), "points must have shape"),
        (np.array([[0.0, np.nan, 0.0]]), "finite"),
    ],
)
def test_bad_query_points_raise(points: np.ndarray, message: str) -> None:
    res, _, _ = _fitted("plane", 6)
    with pytest.raises(InvalidInputError, match=message):
        prediction_std(res, points)
