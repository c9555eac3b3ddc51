"""``converged`` means a minimum consistent with the noise; the solver's own status is kept."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tactile_opt.errors import ConvergenceError
from tactile_opt.fitting import fit
from tactile_opt.fitting.convergence import CHI2_ALPHA, chi2_bound, relative_offset
from tactile_opt.kinds import KINDS, lookup

NOISE = 1e-3
DEFAULT = ("plane", "sphere", "cylinder", "cone", "torus")


def test_no_fit_with_an_rms_above_three_sigma_passes_the_chi2_test() -> None:
    """The χ² bound at α = 1e-6, as an RMS: below 3σ for every N and dof."""
    for dof in (3, 4, 5, 6, 7):
        for n in range(dof, 400):
            assert np.sqrt(chi2_bound(n - dof, CHI2_ALPHA) / n) < 3.0


def test_a_wrong_kind_is_solved_but_not_converged() -> None:
    rng = np.random.default_rng(4)
    _, pts = lookup("sphere").random_patch(rng, 30)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    plane = fit(pts, "plane", sigma=NOISE)
    assert plane.rms > 3 * NOISE
    assert plane.solver_success and plane.consistent is False and not plane.converged
    assert "χ² test failed" in plane.status
    with pytest.raises(ConvergenceError, match="plane fit did not converge: .*χ² test failed"):
        fit(pts, "plane", sigma=NOISE, strict=True)
    unknown = fit(pts, "plane")  # σ estimated: no χ² test
    assert unknown.consistent is None and unknown.converged


@settings(max_examples=25, deadline=None)
@given(
    data_kind=st.sampled_from(DEFAULT),
    fit_kind=st.sampled_from(DEFAULT),
    n=st.integers(8, 40),
    seed=st.integers(0, 2**32 - 1),
)
def test_never_converged_with_an_rms_above_three_sigma(
    data_kind: str, fit_kind: str, n: int, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    _, pts = lookup(data_kind).random_patch(rng, n)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    if n < lookup(fit_kind).dof:
        return
    try:
        res = fit(pts, fit_kind, sigma=NOISE)
    except ConvergenceError:  # e.g. no ring torus fits 8 touches of a cone: a typed answer
        return
    assert not (res.converged and res.rms > 3 * NOISE), res.status
    if res.converged:
        assert res.solver_success and res.consistent and res.relative_offset <= 1e-3


@pytest.mark.parametrize("name", tuple(KINDS))
def test_the_relative_offset_is_small_only_at_the_minimum(name: str) -> None:
    rng = np.random.default_rng(8)
    _, pts = lookup(name).random_patch(rng, 30)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    res = fit(pts, name, sigma=NOISE)
    assert res.relative_offset <= 1e-3
    from tactile_opt.fitting.solvers import CompiledFit, bucket_size, compiled_fit

    cf = compiled_fit(name, bucket_size(30))
    p = CompiledFit.pack(res.frame.to_local(pts), np.ones(30), res.reference, cf.bucket)
    moved = res.minimal_params + 0.05 * np.sqrt(np.diag(res.minimal_covariance)) * 40
    r = cf.residuals(moved, p, 30)
    assert relative_offset(cf.jac(moved, p, 30), np.ones(30), r, NOISE / res.frame.scale) > 1e-3
