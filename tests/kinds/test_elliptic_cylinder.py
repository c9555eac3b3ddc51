"""The elliptic-cylinder kind: its CasADi distance against the exact one, its measures."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.fitting import fit
from tactile_opt.fitting.solvers import CompiledFit, compiled_fit
from tactile_opt.geometry import Cylinder, EllipticCylinder
from tactile_opt.kinds import local_frame, lookup

KIND = lookup("elliptic_cylinder")


@settings(max_examples=30, deadline=None)
@given(
    eccentricity=st.floats(0.0, 0.95),
    band=st.sampled_from((0.1, 0.2, 0.5)),
    seed=st.integers(0, 2**32 - 1),
)
def test_unrolled_newton_distance_matches_the_exact_distance(
    eccentricity: float, band: float, seed: int
) -> None:
    """Points within ``band`` × the semi-minor axis ``b`` of the wall (touches are millimetres
    from a ~0.1 m wall): exact to rounding within 0.2 b at any eccentricity up to 0.95, within
    1e-6 b at 0.5 b up to e = 0.8 (8 Newton steps from the circle's angle; far inside a very
    flat ellipse, near its evolute, the steps may stop short)."""
    if band > 0.2 and eccentricity > 0.8:
        return
    rng = np.random.default_rng(seed)
    ell = EllipticCylinder.from_eccentricity(
        rng.normal(0, 0.3, 3), rng.normal(size=3), rng.normal(size=3), 0.1, eccentricity
    )
    pts = ell.sample(rng, 32)
    pts = pts + (rng.uniform(-band, band, 32) * ell.semi_minor)[:, None] * ell.normal_at(pts)
    frame = local_frame(pts, np.ones(32))
    theta, r0 = KIND.to_minimal(ell, frame)
    cf = compiled_fit("elliptic_cylinder", 32)
    d = cf.residuals(theta, CompiledFit.pack(frame.to_local(pts), np.ones(32), r0, 32), 32)
    tol = (1e-13 if band <= 0.2 else 1e-6) * ell.semi_minor
    assert np.max(np.abs(d * frame.scale - ell.signed_distance(pts))) <= tol


def test_measures_report_the_ovality() -> None:
    ell = EllipticCylinder([0, 0, 0], [0, 0, 1], [1, 0, 0], 0.107, 0.093)
    m = KIND.measures(ell)
    assert m["ovality"] == pytest.approx(0.014 / 0.1)
    assert m["mean_radius"] == pytest.approx(0.1)
    assert (m["semi_major"], m["semi_minor"]) == (0.107, 0.093)


def test_a_cylinder_warm_starts_an_oval_bore_and_the_fit_reports_its_ovality() -> None:
    rng = np.random.default_rng(11)
    ell = EllipticCylinder.from_eccentricity([0.1, 0, 0], [0.1, 0.2, 1.0], [1, 0, 0], 0.115, 0.5)
    pts = ell.sample(rng, 40, height_range=(-0.1, 0.1)) + rng.normal(0, 1e-3, (40, 3))
    cyl = fit(pts, "cylinder", sigma=1e-3)
    res = fit(pts, "elliptic_cylinder", sigma=1e-3, initial=cyl)
    assert res.converged, res.status
    assert not cyl.converged  # an oval bore is not a circular one at 1 mm noise
    assert res.measures["ovality"] == pytest.approx(ell.ovality, abs=6 * 1e-3 / 0.115)
    std = res.std
    for name in ("semi_major", "semi_minor"):
        assert abs(res.primitive.dimensions()[name] - ell.dimensions()[name]) <= 6 * std[name]


def test_a_circular_bore_has_no_orientation() -> None:
    """At zero ovality the major direction is undetermined: the covariance is infinite."""
    rng = np.random.default_rng(2)
    cyl = Cylinder([0, 0, 0], [0, 0, 1], 0.1)
    pts = cyl.sample(rng, 30, height_range=(-0.1, 0.1))
    res = fit(pts, "elliptic_cylinder", initial=cyl)
    assert res.primitive.semi_major - res.primitive.semi_minor < 1e-9
    assert not res.converged and "singular information matrix" in res.status
