"""Covariance and Cramér–Rao bound against Monte-Carlo spreads."""

from __future__ import annotations

import numpy as np
import pytest
from fitting_cases import NOISE, patch

from tactile_opt.errors import DegenerateError, InvalidInputError
from tactile_opt.fitting import crb, fit
from tactile_opt.geometry import Cylinder, Sphere

#: Replicates of the Monte-Carlo checks. The sample standard deviation of 200 Gaussian draws
#: has a relative standard error of 1/√(2·199) ≈ 5 %, so the issue's 20 % band is 4 s.e.
REPLICATES = 200
BAND = 0.20


@pytest.mark.parametrize(
    ("kind", "dimension"),
    [("sphere", "radius"), ("cylinder", "radius"), ("cone", "half_angle")],
)
def test_covariance_matches_monte_carlo_spread(
    kind: str, dimension: str, rng: np.random.Generator
) -> None:
    prim, nominal = patch(kind, rng, 30)
    bound = crb(prim, nominal, NOISE)
    values, predicted = [], []
    for _ in range(REPLICATES):
        noisy = nominal + rng.normal(0.0, NOISE, nominal.shape)
        res = fit(noisy, kind, sigma=NOISE, initial=prim)  # warm: this tests covariance
        values.append(res.primitive.dimensions()[dimension])
        predicted.append(res.std[dimension])
    spread = float(np.std(values, ddof=1))
    assert np.median(predicted) == pytest.approx(spread, rel=BAND)
    assert bound.std[dimension] == pytest.approx(spread, rel=BAND)


def test_axis_covariance_matches_monte_carlo(rng: np.random.Generator) -> None:
    """The axis-direction block: compare the total angular variance (trace)."""
    prim, nominal = patch("cylinder", rng, 30)
    bound = crb(prim, nominal, NOISE)
    axes = []
    for _ in range(REPLICATES):
        res = fit(nominal + rng.normal(0.0, NOISE, nominal.shape), "cylinder", initial=prim)
        a = res.primitive.axis
        axes.append(a if a @ prim.axis > 0 else -a)
    spread = np.trace(np.cov(np.array(axes).T))
    assert np.trace(bound.covariance[3:6, 3:6]) == pytest.approx(spread, rel=2 * BAND)


def test_crb_scales_with_sigma_and_points(rng: np.random.Generator) -> None:
    prim, pts = patch("sphere", rng, 40)
    a = crb(prim, pts, 1e-3)
    b = crb(prim, pts, 2e-3)
    assert b.std["radius"] == pytest.approx(2 * a.std["radius"], rel=1e-9)
    fewer = crb(prim, pts[:10], 1e-3)
    assert fewer.std["radius"] > a.std["radius"]


def test_crb_bad_input() -> None:
    sph = Sphere([0, 0, 0], 0.1)
    pts = sph.sample(np.random.default_rng(0), 10)
    with pytest.raises(InvalidInputError, match="sigma must be finite and > 0"):
        crb(sph, pts, -1.0)
    cyl = Cylinder([0, 0, 0], [0, 0, 1], 0.1)
    ring = cyl.sample(np.random.default_rng(0), 10, height_range=(0.0, 0.0))
    with pytest.raises(DegenerateError, match="coplanar"):
        crb(cyl, ring, 1e-3)
