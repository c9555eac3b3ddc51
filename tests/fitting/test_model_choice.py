"""fit_best: the χ² test and the BIC pick the generating kind on noisy partial patches."""

from __future__ import annotations

import numpy as np
import pytest
from fitting_cases import NOISE, patch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tactile_opt.errors import TooFewPointsError, UnknownNameError
from tactile_opt.fitting import adequate, bic, fit, fit_best, registered_kinds
from tactile_opt.fitting.convergence import chi2_bound
from tactile_opt.kinds import KINDS

#: Level of the property tests' own χ² bounds: a false alarm once in a million examples.
STRICT = 1e-6


def _noisy_patch(kind: str, seed: int, n: int) -> tuple[object, np.ndarray]:
    rng = np.random.default_rng(seed)
    truth, pts = patch(kind, rng, n)
    return truth, pts + rng.normal(0.0, NOISE, (n, 1)) * truth.normal_at(pts)


def test_default_candidates_are_every_registered_kind() -> None:
    assert registered_kinds() == tuple(KINDS)
    _, pts = _noisy_patch("cylinder", 0, 30)
    choice = fit_best(pts, sigma=NOISE)
    assert {r.kind for r in choice.ranking} | set(choice.skipped) == set(KINDS)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(sorted(KINDS)), seed=st.integers(0, 2**32 - 1),
       n=st.integers(24, 40))
def test_choice_explains_the_points_and_gains_only_noise(kind: str, seed: int, n: int) -> None:
    """The winner is adequate; a kind other than the generating one wins by no more than
    the χ² noise of its extra parameters (a bound that fails once in a million)."""
    _, pts = _noisy_patch(kind, seed, n)
    choice = fit_best(pts, sigma=NOISE)
    assert choice.adequate
    own = next(r for r in choice.ranking if r.kind == kind)
    assert adequate(own.result, NOISE, STRICT)
    if choice.kind != kind:
        win = choice.ranking[0]
        extra = max(win.result.dof - own.result.dof, 1)
        assert own.score - win.score <= chi2_bound(extra, STRICT)
        assert win.result.dof >= own.result.dof  # never a kind too simple for the points


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_generating_kind_is_chosen(kind: str, rng: np.random.Generator) -> None:
    wins = 0
    for _ in range(10):
        truth, pts = patch(kind, rng, 30)
        pts = pts + rng.normal(0.0, NOISE, (30, 1)) * truth.normal_at(pts)
        choice = fit_best(pts, sigma=NOISE)
        wins += choice.kind == kind
    # a plane wrongly beaten needs χ² gains > ln 30 ≈ 3.4 from one extra parameter
    # (p ≈ 0.02 per trial and alternative); allow one miss in ten, two for the plane, which
    # every other kind nests (a sphere, cylinder or cone of huge radius: five alternatives)
    assert wins >= (8 if kind == "plane" else 9)


def test_ranking_is_sorted_and_scores_are_bic(rng: np.random.Generator) -> None:
    _, pts = patch("cylinder", rng, 20)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    choice = fit_best(pts, ["plane", "cylinder", "cone"], sigma=NOISE)
    keys = [(not r.result.converged, not r.adequate, r.score) for r in choice.ranking]
    assert keys == sorted(keys)
    plane = next(r for r in choice.ranking if r.kind == "plane")
    assert choice.kind == "cylinder" and not plane.adequate
    cyl = fit(pts, "cylinder", sigma=NOISE)
    assert choice.ranking[0].score == pytest.approx(bic(cyl, NOISE), rel=1e-6)


def test_kinds_with_too_few_points_are_skipped(rng: np.random.Generator) -> None:
    _, pts = patch("sphere", rng, 6)
    choice = fit_best(pts, ["sphere", "torus"], sigma=NOISE)
    assert choice.kind == "sphere"
    assert "torus fit needs at least 7 points" in choice.skipped["torus"]


@pytest.mark.parametrize(
    ("kinds", "error", "message"),
    [
        (["plane", "blob"], UnknownNameError, "unknown fit kind 'blob'"),
        ([], TooFewPointsError, "at least one candidate kind"),
        (["torus"], TooFewPointsError, "no candidate kind could be fitted: torus"),
    ],
)
def test_bad_kinds(kinds, error, message, rng: np.random.Generator) -> None:  # type: ignore[no-untyped-def]
    _, pts = patch("sphere", rng, 6)
    with pytest.raises(error, match=message):
        fit_best(pts, kinds)


def test_an_inadequate_fit_never_wins() -> None:
    """A plane through a 60° bore arc has a huge χ²; with the BIC penalty alone a kind with
    fewer parameters could still rank first if its χ² were ignored."""
    _, pts = _noisy_patch("cylinder", 5, 12)
    choice = fit_best(pts, ["plane", "cylinder"], sigma=NOISE)
    plane = next(r for r in choice.ranking if r.kind == "plane")
    assert not plane.adequate and choice.kind == "cylinder" and choice.adequate
