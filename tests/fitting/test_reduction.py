"""Large point sets: the stratified subsample, and a fit refined on all points that reaches the
optimum of the whole set (an independent scipy least-squares oracle), with its covariance."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import least_squares

from tactile_opt.fitting import fit
from tactile_opt.fitting.reduction import REDUCE_ABOVE, SUBSAMPLE, stratified_subsample
from tactile_opt.geometry import Cylinder, Sphere

NOISE = 1e-3  # [m]
N = 20_000  # well above REDUCE_ABOVE, so the fit is reduced


def _noisy(prim, pts: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return pts + rng.normal(0.0, NOISE, len(pts))[:, None] * prim.normal_at(pts)


def _sphere_oracle(pts: np.ndarray, x0: np.ndarray):
    return least_squares(lambda x: np.linalg.norm(pts - x[:3], axis=1) - x[3], x0,
                         method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)


def _cylinder_oracle(pts: np.ndarray, cyl: Cylinder):
    """Least squares over (offset u, v of the axis point, axis tilts a, b, radius)."""
    e1 = np.cross(cyl.axis, [1.0, 0.0, 0.0] if abs(cyl.axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(cyl.axis, e1)

    def res(x):
        axis = cyl.axis + x[2] * e1 + x[3] * e2
        axis = axis / np.linalg.norm(axis)
        rel = pts - (cyl.point + x[0] * e1 + x[1] * e2)
        return np.linalg.norm(np.cross(rel, axis), axis=1) - x[4]

    return least_squares(res, [0, 0, 0, 0, cyl.radius], method="lm", xtol=1e-15, ftol=1e-15,
                         gtol=1e-15)


def test_a_large_sphere_fit_is_the_optimum_of_all_points() -> None:
    rng = np.random.default_rng(11)
    truth = Sphere([0.3, -0.1, 0.2], 0.12)
    pts = _noisy(truth, truth.sample(rng, N, direction=[0.2, 0.4, 1.0], cap_angle=1.2), rng)
    res = fit(pts, "sphere")
    assert res.converged and res.n_points == N and "subsample" in res.status
    oracle = _sphere_oracle(pts, np.r_[truth.center, truth.radius])
    cost = 2.0 * oracle.cost  # scipy's cost is half the sum of squares
    assert res.cost <= cost * (1 + 1e-9)
    np.testing.assert_allclose(res.primitive.center, oracle.x[:3], atol=1e-9)
    assert abs(res.primitive.radius - oracle.x[3]) < 1e-9
    # the covariance is of all N points: the oracle's σ̂² (JᵀJ)⁻¹
    sigma = np.sqrt(cost / (N - 4))
    cov = sigma**2 * np.linalg.inv(oracle.jac.T @ oracle.jac)
    assert abs(res.sigma - sigma) < 1e-6 * sigma
    assert res.std["radius"] == pytest.approx(np.sqrt(cov[3, 3]), rel=1e-3)
    # and the truth lies within the noise: 5 standard errors
    assert abs(res.primitive.radius - truth.radius) < 5 * res.std["radius"]


def test_a_large_cylinder_fit_is_the_optimum_of_all_points() -> None:
    rng = np.random.default_rng(12)
    truth = Cylinder([0.1, 0.2, -0.3], [0.3, -0.2, 1.0], 0.09)
    pts = truth.sample(rng, N, angle_range=(0.0, 2.5), height_range=(-0.15, 0.15))
    pts = _noisy(truth, pts, rng)
    res = fit(pts, "cylinder")
    assert res.converged and res.n_points == N
    oracle = _cylinder_oracle(pts, truth)
    assert res.cost <= 2.0 * oracle.cost * (1 + 1e-9)
    assert abs(res.primitive.radius - oracle.x[4]) < 1e-8
    assert abs(res.primitive.radius - truth.radius) < 5 * res.std["radius"]
    assert res.std["radius"] < 3 * NOISE / np.sqrt(N) * 10  # all N points inform it


def test_weights_are_kept_and_zero_weights_dropped() -> None:
    rng = np.random.default_rng(13)
    truth = Sphere([0.0, 0.0, 0.0], 0.1)
    pts = _noisy(truth, truth.sample(rng, 6000, cap_angle=1.0), rng)
    w = np.ones(6000)
    w[::2] = 0.0
    w[1::4] = 2.0
    res = fit(pts, "sphere", weights=w, sigma=NOISE)
    live = w > 0
    oracle = least_squares(
        lambda x: np.sqrt(w[live]) * (np.linalg.norm(pts[live] - x[:3], axis=1) - x[3]),
        [0, 0, 0, 0.1], method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert abs(res.primitive.radius - oracle.x[3]) < 1e-9
    assert res.n_points == 6000 and np.all(np.isfinite(res.residuals))


@given(n=st.integers(1, 3 * SUBSAMPLE), size=st.integers(1, SUBSAMPLE), seed=st.integers(0, 99))
def test_subsample_properties(n, size, seed) -> None:
    rng = np.random.default_rng(seed)
    local = rng.normal(size=(n, 3)) * rng.uniform(0.0, 2.0, 3)  # flat sets included
    w = (rng.random(n) > 0.2).astype(float)
    idx = stratified_subsample(local, w, size)
    assert len(idx) == min(size, int(np.count_nonzero(w)))
    assert np.all(np.diff(idx) > 0) and np.all(w[idx] > 0)
    np.testing.assert_array_equal(idx, stratified_subsample(local, w, size))  # deterministic


def test_subsample_is_proportional() -> None:
    # a quarter of the points on one side: about a quarter of the subsample there
    rng = np.random.default_rng(5)
    local = np.vstack([rng.uniform(-1, 0, (2500, 3)), rng.uniform(0, 1, (7500, 3))])
    idx = stratified_subsample(local, np.ones(10_000), SUBSAMPLE)
    share = np.mean(idx < 2500)
    assert abs(share - 0.25) < 0.02
    assert REDUCE_ABOVE >= SUBSAMPLE
