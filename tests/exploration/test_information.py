"""The c-optimal gain: information on the dimension that limits a primitive's identification."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import InvalidInputError
from tactile_opt.exploration.information import (
    distance_gradients,
    information_gain,
    limiting_dimension,
    primitive_information_gain,
)
from tactile_opt.fitting import fit
from tactile_opt.geometry import Cone, Plane, Torus

SIGMA = 1e-3


def _spd(rng: np.random.Generator, n: int, scale: float) -> np.ndarray:
    a = rng.normal(size=(n, n)) * scale
    return a @ a.T + np.eye(n) * scale**2 * 0.1


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(2, 8))
def test_c_gain_is_the_log_decrease_of_one_marginal_variance(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    cov = _spd(rng, n, 1e-2)
    g = rng.normal(size=(3, n))
    k = int(rng.integers(n))
    for gi, got in zip(g, information_gain(cov, g, SIGMA, "C", k), strict=True):
        post = np.linalg.inv(np.linalg.inv(cov) + np.outer(gi, gi) / SIGMA**2)
        assert got == pytest.approx(0.5 * np.log(cov[k, k] / post[k, k]), rel=1e-6, abs=1e-12)


def test_c_gain_needs_its_dimension() -> None:
    with pytest.raises(InvalidInputError, match="needs the index"):
        information_gain(np.eye(2), np.ones((1, 2)), SIGMA, "C")
    with pytest.raises(InvalidInputError, match="outside the 2 parameters"):
        information_gain(np.eye(2), np.ones((1, 2)), SIGMA, "C", 5)


def test_the_limiting_dimension_is_the_one_of_largest_relative_variance() -> None:
    torus = Torus([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.3, 0.1)
    cov = np.eye(8) * 1e-8
    cov[6, 6] = (0.01 * 0.3) ** 2  # major radius: 1 % relative std
    cov[7, 7] = (0.02 * 0.1) ** 2  # minor radius: 2 %
    assert limiting_dimension(torus, cov) == 7
    cov[6, 6] = (0.03 * 0.3) ** 2
    assert limiting_dimension(torus, cov) == 6


def test_a_plane_judged_on_no_dimension_falls_back_to_d() -> None:
    plane = Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    rng = np.random.default_rng(3)
    cov = _spd(rng, plane.to_params().size, 1e-3)
    x = rng.normal(size=(4, 3)) * [0.1, 0.1, 0.0]
    g = distance_gradients(plane, x)
    assert limiting_dimension(plane, cov) is None
    np.testing.assert_array_equal(
        primitive_information_gain(plane, cov, g, SIGMA, "C"), information_gain(cov, g, SIGMA)
    )


def test_c_places_a_taper_touch_at_its_end_to_pin_the_half_angle() -> None:
    # a reducer's taper touched in a band of heights: the half-angle is pinned by a touch at
    # the band's far end, not by one in its middle, which D values for the apex and axis too
    truth = Cone([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], np.deg2rad(15.0))
    rng = np.random.default_rng(11)
    h = rng.uniform(0.30, 0.40, 30)
    u = rng.uniform(0.0, 2 * np.pi, 30)
    rho = h * np.tan(truth.half_angle)
    pts = np.column_stack([rho * np.cos(u), rho * np.sin(u), h]) + rng.normal(0, SIGMA, (30, 3))
    res = fit(pts, "cone", sigma=SIGMA)
    cone = res.primitive
    probe_h = np.array([0.35, 0.45])  # the middle of the band, and beyond its end
    probe = np.column_stack([probe_h * np.tan(truth.half_angle), [0.0, 0.0], probe_h])
    g = distance_gradients(cone, cone.project(probe))
    c_mid, c_end = primitive_information_gain(cone, res.covariance, g, SIGMA, "C")
    d_mid, d_end = primitive_information_gain(cone, res.covariance, g, SIGMA, "D")
    assert limiting_dimension(cone, res.covariance) == 6  # the half-angle
    assert c_end > 10.0 * c_mid  # seeds 0-4 of this set-up: 28-266x
    assert c_end / c_mid > d_end / d_mid  # D: 6-10x
