"""Automatic starts that need no guess: peers' test tori, full rings, and random partial
patches of every kind (random dimensions and poses)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.stats import chi2

from tactile_opt.errors import ConvergenceError
from tactile_opt.fitting import fit
from tactile_opt.geometry import Torus
from tactile_opt.kinds import KINDS, identified, lookup
from tactile_opt.kinds.patches import random_pose

NOISE = 1e-3
NAMES = tuple(KINDS)
#: Noise level stated for noise-free points (the χ² test needs one) [m].
EXACT_FLOOR = 1e-6
#: Kinds whose automatic start reaches the optimum in >= 99 %, not always (issue 15's goal).
BEST_EFFORT = ("torus", "cone")


def geomfitty_torus() -> tuple[Torus, np.ndarray]:
    """geomfitty's torus test: 16 exact points (R 2, r 1) — inner and outer equators and the
    top and bottom circles at four azimuths — shifted by (1, 1, 0)."""
    quarter = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]], dtype=float)
    rings = [np.column_stack([k * quarter, np.full(4, z)]) for k, z in ((1, 0), (3, 0))]
    rings += [np.column_stack([2 * quarter, np.full(4, z)]) for z in (1.0, -1.0)]
    return Torus([1, 1, 0], [0, 0, 1], 2.0, 1.0), np.vstack(rings) + np.array([1.0, 1.0, 0.0])


def open3d_torus() -> tuple[Torus, np.ndarray]:
    """The vertices of Open3D's default torus mesh, pyRANSAC-3D's test torus: R 5, r 0.5,
    30 azimuths × 20 tube angles (600 points)."""
    u = np.repeat(np.arange(30) * 2 * np.pi / 30, 20)
    v = np.tile(np.arange(20) * 2 * np.pi / 20, 30)
    rad = 5.0 + 0.5 * np.cos(v)
    pts = np.column_stack([rad * np.cos(u), rad * np.sin(u), 0.5 * np.sin(v)])
    return Torus([0, 0, 0], [0, 0, 1], 5.0, 0.5), pts


@pytest.mark.parametrize("case", [geomfitty_torus, open3d_torus])
def test_peer_tori_are_recovered_without_a_guess(case) -> None:  # type: ignore[no-untyped-def]
    truth, pts = case()
    res = fit(pts, "torus")
    assert res.converged, res.status
    assert res.primitive.isclose(truth, atol=1e-8)


@settings(max_examples=12, deadline=None)
@given(n=st.sampled_from((40, 60, 100, 200)), seed=st.integers(0, 2**32 - 1))
def test_noise_free_full_rings_are_recovered(n: int, seed: int) -> None:
    """Points around the whole ring (R 0.3, r 0.1): the closed ring once fooled the start."""
    rng = np.random.default_rng(seed)
    truth = Torus([0, 0, 0], [0, 0, 1], 0.3, 0.1).transformed(*random_pose(rng))
    res = fit(truth.sample(rng, n), "torus")
    assert res.converged, res.status
    assert res.primitive.isclose(truth, atol=1e-8)


@settings(max_examples=30, deadline=None)
@given(name=st.sampled_from(NAMES), n=st.integers(12, 40), seed=st.integers(0, 2**32 - 1))
@example(name="torus", n=14, seed=12903)  # a local minimum, reported as not converged
@example(name="torus", n=15, seed=8681)  # every start solved diverges: ConvergenceError
def test_noise_free_random_patches_are_recovered(name: str, n: int, seed: int) -> None:
    """Plane, sphere, cylinder and elliptic cylinder: always recovered. Torus and cone (the
    fit benchmark's goal: >= 99 % reach the optimum, ``benchmarks/results/fitting_init.md``):
    recovered, or the fit says it is not — under a noise floor of 1 µm its χ² test fails
    (e.g. a 14-point torus patch, seed 12903, ends in a local minimum at RMS 12 mm), or it
    raises :class:`~tactile_opt.errors.ConvergenceError` when no start it solved gave a valid
    torus (a 15-point patch, seed 8681, a random example of the default run: its 4 + 4 solved
    starts all diverged; the optimum's start ranks 10th of 148 after 20 screening steps; 0 of
    500 further random torus patches raise)."""
    truth, pts = lookup(name).random_patch(np.random.default_rng(seed), n)
    try:
        res = fit(pts, name, sigma=EXACT_FLOOR)
    except ConvergenceError as exc:
        if name not in BEST_EFFORT:
            raise
        assert "no valid" in str(exc)
        return
    if name in BEST_EFFORT and not res.converged:
        assert res.rms > 3 * EXACT_FLOOR, res.status  # not converged: indeed not the optimum
        return
    assert res.converged and res.rms < 1e-9, res.status
    assert identified(res.primitive, truth, 1e-6, max_axis_angle=1e-6)


@settings(max_examples=30, deadline=None)
@given(name=st.sampled_from(NAMES), n=st.integers(12, 40), seed=st.integers(0, 2**32 - 1))
@example(name="cylinder", n=12, seed=192852)  # Gauss–Newton crawls; the Ipopt polish converges
@example(name="elliptic_cylinder", n=13, seed=2717)  # linear std 6.1x short: see the docstring
@example(name="torus", n=12, seed=89162)  # the shortlist held one wrong basin: widened
def test_noisy_random_patches_reach_the_optimum_and_the_truth(
    name: str, n: int, seed: int
) -> None:
    """1 mm noise: the automatic fit is no worse than a fit started at the truth, converged,
    and every dimension is within 6 of its standard deviations of the truth, or the truth
    lies in the fit's 6σ likelihood region (``χ²(truth) − χ²(fit) ≤ χ²_{1−2·10⁻⁹}(dof)``).

    The standard deviations are the linearised ones. On a few touches of a curved patch the
    likelihood is far from quadratic and they say too little: 13 touches of an elliptic
    cylinder (6 residual degrees of freedom; a CI random example) put the fitted major
    axis 100° from the true one and a semi-axis 6.1 of its linear standard deviations off,
    while the truth is at a χ² only 11.5 above the fit's (its likelihood region at 3.4σ)."""
    rng = np.random.default_rng(seed)
    truth, pts = lookup(name).random_patch(rng, n)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    try:
        warm = fit(pts, name, sigma=NOISE, initial=truth)
    except ConvergenceError:
        # no valid primitive even from the truth: the unconstrained optimum of a fat torus
        # patch can be a spindle torus (r > R; 1 of the 300 tori of fitting_init.md, seed
        # 2028), and then the automatic fit must say so too
        with pytest.raises(ConvergenceError, match="no valid"):
            fit(pts, name, sigma=NOISE)
        return
    res = fit(pts, name, sigma=NOISE)
    assert res.cost <= warm.cost * (1 + 1e-6), (res.status, warm.status)
    assert res.converged, res.status
    d = truth.signed_distance(pts)
    excess = float(d @ d - res.cost) / NOISE**2  # >= 0: the fit is the optimum
    region = float(chi2.ppf(1.0 - 1.97e-9, res.dof))  # the two-sided 6σ level
    for dim, value in truth.dimensions().items():
        off = abs(res.primitive.dimensions()[dim] - value)
        assert off <= 6 * res.std[dim] or excess <= region, (dim, off / res.std[dim], excess)


def test_a_shortlist_failing_the_chi2_test_is_widened() -> None:
    """A 12-touch torus patch (a CI random example) whose four shortlisted starts all end in
    one local minimum at RMS 5.6 σ: with σ given, the reserve of ranked starts is solved
    until the χ² test passes, which reaches the fit started at the truth; with σ estimated
    there is no test to fail, and the shortlist's minimum is returned."""
    rng = np.random.default_rng(89162)
    truth, pts = lookup("torus").random_patch(rng, 12)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    res = fit(pts, "torus", sigma=NOISE)
    warm = fit(pts, "torus", sigma=NOISE, initial=truth)
    assert res.converged and "more of 60 solved" in res.status, res.status
    assert res.n_starts > 4
    assert res.cost <= warm.cost * (1 + 1e-6)
    free = fit(pts, "torus")
    assert free.n_starts == 4 and "more of" not in free.status
    assert free.cost > 100 * warm.cost  # the basin the widening escapes
