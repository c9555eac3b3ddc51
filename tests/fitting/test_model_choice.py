"""fit_best: the χ² test and the BIC pick the generating kind on noisy partial patches."""

from __future__ import annotations

import numpy as np
import pytest
from fitting_cases import NOISE, patch
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from tactile_opt.errors import InvalidInputError, TooFewPointsError, UnknownNameError
from tactile_opt.fitting import adequate, bic, fit, fit_best, registered_kinds
from tactile_opt.fitting.convergence import chi2_bound
from tactile_opt.fitting.model_choice import extra_parameters_significant
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.geometry import Cone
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
@example(kind="cone", seed=6761730, n=28)
def test_choice_explains_the_points_and_gains_only_noise(kind: str, seed: int, n: int) -> None:
    """The winner is adequate; a kind other than the generating one wins by no more than
    the χ² noise of its extra parameters (a bound that fails once in a million); a simpler
    kind with a worse BIC wins only by the nested rule (module docstring of
    :mod:`~tactile_opt.fitting.model_choice`, step 3): it is a limit of the generating kind,
    it explains the points at the strict level, and the generating kind's extra parameters
    are not significant over it."""
    _, pts = _noisy_patch(kind, seed, n)
    choice = fit_best(pts, sigma=NOISE)
    assert choice.adequate
    own = next(r for r in choice.ranking if r.kind == kind)
    assert adequate(own.result, NOISE, STRICT)
    if choice.kind != kind:
        win = choice.ranking[0]
        extra = max(win.result.dof - own.result.dof, 1)
        assert own.score - win.score <= chi2_bound(extra, STRICT)
        if win.result.dof < own.result.dof and win.score > own.score:
            # e.g. cone seed 6761730, n 28 (a CI random example): a tilted cylinder explains
            # the 115° sector of a 26° cone within the noise, and the cone's half-angle
            # lowers the χ² by 8.6, under the nested bound of 10.8
            assert win.kind in kind_spec(kind).limits
            assert adequate(win.result, NOISE, STRICT)
            assert not extra_parameters_significant(own.result, win.result, NOISE)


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


def test_every_limit_is_a_registered_kind_with_fewer_parameters() -> None:
    for name, kind in KINDS.items():
        for lim in kind.limits:
            assert lim in KINDS and KINDS[lim].dof < kind.dof, (name, lim)
    assert KINDS["cone"].limits == ("cylinder",)
    assert KINDS["elliptic_cylinder"].limits == ("cylinder",)


@pytest.mark.parametrize("seed", [126, 128])
def test_a_cone_of_chance_half_angle_does_not_beat_its_cylinder(seed: int) -> None:
    """Cylinder patches (30 touches, 1 mm) on which the cone's χ² drop beats the BIC's ln 30
    (3.4) but not the likelihood-ratio bound χ²₁(0.999) = 10.8: the BIC alone picks the cone
    (found among seeds 0–130, about 1 in 40 as a 1-dof χ² predicts)."""
    rng = np.random.default_rng(seed)
    truth, pts = patch("cylinder", rng, 30)
    pts = pts + rng.normal(0.0, NOISE, (30, 1)) * truth.normal_at(pts)
    cyl, cone = fit(pts, "cylinder", sigma=NOISE), fit(pts, "cone", sigma=NOISE)
    assert bic(cone, NOISE) < bic(cyl, NOISE)  # what the BIC alone would choose
    assert not extra_parameters_significant(cone, cyl, NOISE)
    assert fit_best(pts, sigma=NOISE).kind == "cylinder"


def test_a_shallow_real_cone_beats_its_cylinder() -> None:
    """A 0.06 rad taper over 0.3 m of slant (its radius changes by 18 mm, 18 σ) is a cone."""
    rng = np.random.default_rng(3)
    truth = Cone([0.1, -0.2, 0.3], [0.2, 0.3, 1.0], 0.06)
    pts = truth.sample(rng, 30, slant_range=(1.6, 1.9), angle_range=(0.0, 2.0))
    pts = pts + rng.normal(0.0, NOISE, (30, 1)) * truth.normal_at(pts)
    cyl, cone = fit(pts, "cylinder", sigma=NOISE), fit(pts, "cone", sigma=NOISE)
    assert extra_parameters_significant(cone, cyl, NOISE)
    assert fit_best(pts, sigma=NOISE).kind == "cone"


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(["cylinder", "cone", "elliptic_cylinder"]),
       seed=st.integers(0, 2**32 - 1), n=st.integers(20, 40))
def test_a_nested_kind_wins_only_with_significant_extra_parameters(
    kind: str, seed: int, n: int
) -> None:
    """Whatever the points, a winner that has a limit kind beats an adequate fit of that kind
    only with a significant χ² drop (model_choice, step 3)."""
    _, pts = _noisy_patch(kind, seed, n)
    choice = fit_best(pts, sigma=NOISE)
    by_kind = {r.kind: r for r in choice.ranking}
    for lim in KINDS[choice.kind].limits:
        base = by_kind.get(lim)
        if base is not None and base.adequate and base.result.converged:
            assert extra_parameters_significant(choice.best, base.result, NOISE)


def test_extra_parameters_significant_needs_a_simpler_fit(rng: np.random.Generator) -> None:
    _, pts = patch("cylinder", rng, 20)
    cyl = fit(pts + rng.normal(0.0, NOISE, pts.shape), "cylinder", sigma=NOISE)
    assert extra_parameters_significant(cyl, cyl, NOISE)  # no extra parameter: nothing to test
    with pytest.raises(InvalidInputError):
        extra_parameters_significant(cyl, cyl, -1.0)
