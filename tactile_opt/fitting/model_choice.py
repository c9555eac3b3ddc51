r"""Choosing the primitive kind of a point set: :func:`fit_best`.

Each candidate kind is fitted and scored by the Bayesian information criterion on the
geometric residuals. With a known noise level σ (the usual case: the touch sensor's noise)

.. math:: \mathrm{BIC} = \frac{\sum_i w_i d_i^2}{σ^2} + k \ln N,

and with σ unknown ``BIC = N ln(Σ w d² / N) + k ln N``; ``k`` is the kind's number of
degrees of freedom (plane 3, sphere 4, cylinder 5, cone 6, torus 7) and ``N`` the number of
points. An extra parameter must lower the χ² by more than ``ln N`` (≈ 2.5–4.4 for 12–80
touches), so noise alone does not turn a plane into a huge sphere or a cylinder into a cone
with a tiny angle. The lowest score wins; unconverged fits rank after converged ones.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import as_instance, as_length, as_names, as_points
from tactile_opt.errors import ConvergenceError, DegenerateError, TooFewPointsError
from tactile_opt.fitting.nls import fit
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.fitting.result import FitResult
from tactile_opt.geometry import Primitive

__all__ = ["DEFAULT_KINDS", "ModelChoice", "RankedFit", "bic", "fit_best"]

#: Kinds tried by :func:`fit_best` unless told otherwise.
DEFAULT_KINDS = ("plane", "sphere", "cylinder", "cone", "torus")


def bic(result: FitResult, sigma: float | None = None) -> float:
    """The BIC of a fit (see the module docstring); ``sigma`` [m] or None to use the
    profile likelihood with σ unknown."""
    n = result.n_points
    k = result.dof
    if sigma is not None:
        return float(result.cost / sigma**2 + k * np.log(n))
    return float(n * np.log(max(result.cost / n, 1e-300)) + k * np.log(n))


@dataclass(frozen=True)
class RankedFit:
    """One candidate of a model choice."""

    kind: str
    score: float  # BIC, lower is better
    result: FitResult


@dataclass(frozen=True)
class ModelChoice:
    """Outcome of :func:`fit_best`.

    Attributes
    ----------
    best : FitResult
        The winning fit.
    ranking : tuple of RankedFit
        Every successful candidate, best first.
    skipped : dict
        Kind → reason for candidates that could not be fitted (too few points, degenerate).
    """

    best: FitResult
    ranking: tuple[RankedFit, ...]
    skipped: dict[str, str]

    @property
    def kind(self) -> str:
        """Kind of the winner."""
        return self.best.kind


def fit_best(
    points: ArrayLike,
    kinds: Sequence[str] = DEFAULT_KINDS,
    *,
    sigma: float | None = None,
    weights: ArrayLike | None = None,
    initial: Mapping[str, FitResult | Primitive] | None = None,
) -> ModelChoice:
    """Fit every kind in ``kinds`` and keep the one with the lowest BIC.

    Parameters
    ----------
    points : (N, 3) array_like
        Touch points [m].
    kinds : sequence of str
        Candidate kinds (unknown names raise :class:`~tactile_opt.errors.UnknownNameError`).
    sigma : float, optional
        Noise standard deviation [m]; strongly recommended (the criterion is then a χ²).
    weights : (N,) array_like, optional
        Point weights, as in :func:`~tactile_opt.fitting.fit`.
    initial : mapping, optional
        Warm starts by kind (e.g. the previous choice's fits).

    Raises
    ------
    TooFewPointsError
        No candidate kind has enough points.
    DegenerateError
        Every candidate kind was degenerate for these points.
    """
    pts = as_points(points)
    if sigma is not None:
        sigma = as_length(sigma, "sigma")
    if isinstance(kinds, list | tuple) and not kinds:
        raise TooFewPointsError("fit_best needs at least one candidate kind, got none")
    kinds = as_names(kinds, "fit_best kinds")
    for k in kinds:
        kind_spec(k)
    initial = dict(as_instance(initial, Mapping, "fit_best initial") or {})
    ranked: list[tuple[bool, float, RankedFit]] = []
    skipped: dict[str, str] = {}
    for k in kinds:
        try:
            res = fit(pts, k, sigma=sigma, weights=weights, initial=initial.get(k))
        except (TooFewPointsError, DegenerateError, ConvergenceError) as exc:
            skipped[k] = str(exc)
            continue
        score = bic(res, sigma)
        ranked.append((not res.converged, score, RankedFit(k, score, res)))
    if not ranked:
        reasons = "; ".join(f"{k}: {why}" for k, why in skipped.items())
        if all("at least" in why for why in skipped.values()):
            raise TooFewPointsError(f"no candidate kind could be fitted: {reasons}")
        raise DegenerateError(f"no candidate kind could be fitted: {reasons}")
    ranked.sort(key=lambda t: (t[0], t[1]))
    ranking = tuple(t[2] for t in ranked)
    return ModelChoice(ranking[0].result, ranking, skipped)
