"""fit_best: the BIC picks the generating kind on noisy partial patches."""

from __future__ import annotations

import numpy as np
import pytest
from fitting_cases import NOISE, patch

from tactile_opt.errors import TooFewPointsError, UnknownNameError
from tactile_opt.fitting import bic, fit, fit_best


@pytest.mark.parametrize("kind", ["plane", "sphere", "cylinder", "cone"])
def test_generating_kind_is_chosen(kind: str, rng: np.random.Generator) -> None:
    wins = 0
    for _ in range(10):
        _, pts = patch(kind, rng, 30)
        choice = fit_best(pts + rng.normal(0.0, NOISE, pts.shape), sigma=NOISE)
        wins += choice.kind == kind
    # a plane wrongly beaten needs χ² gains > ln 30 ≈ 3.4 from one extra parameter
    # (p ≈ 0.02 per trial); allow one miss in ten
    assert wins >= 9


def test_ranking_is_sorted_and_scores_are_bic(rng: np.random.Generator) -> None:
    _, pts = patch("cylinder", rng, 20)
    pts = pts + rng.normal(0.0, NOISE, pts.shape)
    choice = fit_best(pts, ["plane", "cylinder", "cone"], sigma=NOISE)
    scores = [r.score for r in choice.ranking]
    assert scores == sorted(scores)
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
